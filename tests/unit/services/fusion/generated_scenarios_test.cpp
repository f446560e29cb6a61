/// Layouts nobody tuned daisy for: scenarios drawn by `daisy scenario generate` (scenario/generator.hpp),
/// played in-process through the services' cores (ground_replay.hpp), and the goals asserted for every
/// seed: no measured pose published (primary or the other estimator's) more than 10 cm or 2 deg from the
/// truth; coasted ones (no tag in view: on the constant-velocity model σ 1.2 m after 1 s, on wheel
/// odometry a few cm) as far off as their covariance says: at most 5% beyond three times their position
/// σ, none beyond five; each vehicle's position RMSE <= 2 cm, every target that is not surveyed and
/// was seen at least 5 times chained within 3 cm. DAISY_GENERATED_SEEDS=FIRST-LAST picks the seeds
/// (default 1-10; services_generated_fleets runs fleets 1-6, the `long` tests aisles 1-200 and fleets 1-50); the
/// distribution over the seeds is printed at the end.
/// DAISY_SCENARIO_FILE=FILE plays that file instead.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "../../geometry/test_scenes.hpp"
#include "ground_replay.hpp"
#include "mothership_replay.hpp"
#include "scenario/generator.hpp"
#include "scenario/loader.hpp"

namespace daisy::services::fusion {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

/// The seeds to play: DAISY_GENERATED_SEEDS, or only the first with DAISY_SCENARIO_FILE.
std::pair<int, int> seedRange() {
  int first = 1, last = 10;
  if (const char* s = std::getenv("DAISY_GENERATED_SEEDS")) std::sscanf(s, "%d-%d", &first, &last);
  if (std::getenv("DAISY_SCENARIO_FILE")) last = first;
  return {first, std::max(first, last)};
}

/// The layout of `seed`, or the file DAISY_SCENARIO_FILE names.
scenario::Scenario siteFor(scenario::GeneratedKind kind, int seed) {
  const char* file = std::getenv("DAISY_SCENARIO_FILE");
  if (!file) return scenario::generateScenario(kind, static_cast<std::uint64_t>(seed));
  auto loaded = scenario::loadScenario(file);
  if (!loaded.ok()) throw std::runtime_error(loaded.message());
  return *loaded.scenario;
}

struct SeedOutcome {
  int seed = 0;
  double worst_position_m = 0, worst_rotation_deg = 0, rmse_m = 0, worst_target_m = 0, worst_coasted_m = 0;
  double nees = 0;
  double target_nees = 0;     ///< mean NEES of the chained targets' estimates over their six axes (χ²₆: 6)
  double coasted_sigmas = 0;  ///< the worst coasted position error in units of its own σ
  double fused_target_m = 0;  ///< the worst target of the fleet's fused map
  double fused_nees = 0;      ///< mean NEES of the fused map's targets over their six axes
  double fused_conflicts = 0;
};

void printDistribution(const char* what, std::vector<SeedOutcome> outcomes, double SeedOutcome::*field, double scale,
                       const char* unit) {
  if (outcomes.empty()) return;
  std::sort(outcomes.begin(), outcomes.end(), [&](const auto& a, const auto& b) { return a.*field < b.*field; });
  std::printf("  %-26s median %8.2f %s, worst %8.2f %s (seed %d)\n", what, outcomes[outcomes.size() / 2].*field * scale,
              unit, outcomes.back().*field * scale, unit, outcomes.back().seed);
}

/// Plays every seed of `kind` (or DAISY_SCENARIO_FILE) and checks the bounds for every ground vehicle.
void playGroundSeeds(scenario::GeneratedKind kind) {
  const auto [first, last] = seedRange();
  std::vector<SeedOutcome> outcomes;
  for (int seed = first; seed <= last; ++seed) {
    const scenario::Scenario site = siteFor(kind, seed);
    const auto figures = testing::replayGround(site, Estimator::kRig);
    SeedOutcome o;
    o.seed = seed;
    o.worst_position_m = figures.worst_position_m;
    o.worst_rotation_deg = figures.worst_rotation_rad * kRadToDeg;
    // Every target some vehicle saw 5 times or more is chained in some vehicle's map (the fleet's map: the
    // others localize on it through daisy/map/targets), and every chained estimate is within 3 cm.
    std::map<std::string, std::pair<int, bool>> fleet;  // sightings by all, chained by any
    double target_nees_sum = 0, worst_target_nees = 0;
    int target_nees_count = 0, worst_target_nees_depth = 0;
    for (const auto& t : figures.targets) {
      if (t.surveyed) continue;
      const bool ok = t.status == mapping::TargetStatus::kChained || t.status == mapping::TargetStatus::kCalibrated;
      fleet[t.id].first += t.sightings;
      fleet[t.id].second = fleet[t.id].second || ok;
      if (ok) o.worst_target_m = std::max(o.worst_target_m, t.error_m);
      if (ok && t.nees > 0) {
        target_nees_sum += t.nees;
        ++target_nees_count;
        if (t.nees > worst_target_nees) {
          worst_target_nees = t.nees;
          worst_target_nees_depth = t.depth;
        }
      }
    }
    o.target_nees = target_nees_count ? target_nees_sum / target_nees_count : 0;
    int chained = 0, unchained = 0;
    for (const auto& [id, f] : fleet) {
      if (f.first < 5) continue;
      chained += f.second;
      unchained += !f.second;
      EXPECT_TRUE(f.second) << site.name << ": " << id << " seen " << f.first << " times is in no vehicle's map";
    }
    std::printf("%s: %d frames, targets %d chained (%d not) worst %.2f mm, NEES mean %.1f worst %.1f (depth %d); "
                "worst pose %.2f mm %.3f deg (%s)\n",
                site.name.c_str(), figures.frames, chained, unchained, o.worst_target_m * 1e3, o.target_nees,
                worst_target_nees, worst_target_nees_depth, o.worst_position_m * 1e3,
                o.worst_rotation_deg, figures.worst_where.c_str());
    // The fleet's fused map: the same on every vehicle (each holds every record), and as accurate as the
    // chained targets.
    for (std::size_t i = 1; i < figures.fleet_digests.size(); ++i)
      EXPECT_EQ(figures.fleet_digests[i], figures.fleet_digests[0]) << site.name << ": vehicle " << figures.vehicles[i].id;
    double fused_nees_sum = 0;
    for (const auto& f : figures.fused) {
      o.fused_target_m = std::max(o.fused_target_m, f.error_m);
      fused_nees_sum += f.nees;
      o.fused_conflicts += f.conflicts;
      EXPECT_LE(f.error_m, 0.03) << site.name << ": fused " << f.id;
    }
    o.fused_nees = figures.fused.empty() ? 0 : fused_nees_sum / static_cast<double>(figures.fused.size());
    // The fused covariance claims no more than the truth supports: the mean NEES is not above the 95% band
    // of χ²₆ means (below it is conservative, which the merge's covariance intersection is by design).
    if (!figures.fused.empty()) {
      const double upper = geometry::testing::neesBounds95(static_cast<int>(figures.fused.size()), 6).second;
      EXPECT_LE(o.fused_nees, upper) << site.name << ": the fused map's mean NEES";
    }
    std::printf("  fused map: %zu targets, worst %.2f mm, NEES mean %.2f, %.0f records in conflict, digest %s\n",
                figures.fused.size(), o.fused_target_m * 1e3, o.fused_nees, o.fused_conflicts,
                figures.fleet_digests.empty() ? "-" : mapping::digestToHex(figures.fleet_digests[0]).c_str());
    double nees_sum = 0;
    int nees_count = 0;
    for (const auto& v : figures.vehicles) {
      std::printf("  %s: %d measured poses of %d instants (first at %.2f s), RMSE %.2f mm, worst %.2f mm; seed stream "
                  "worst %.2f mm; coasted %d worst %.1f mm (%.2f sigma, %d beyond 3 sigma)%s, longest without a measured pose %.2f s, recovery worst %.1f mm; "
                  "gated %d; NEES %.2f\n",
                  v.id.c_str(), v.measured.count, v.instants, v.first_pose_t_s, v.measured.positionRmse() * 1e3,
                  v.measured.max_position_m * 1e3, v.seed.max_position_m * 1e3, v.coasted.count,
                  v.coasted.max_position_m * 1e3, v.coasted.max_position_sigmas, v.coasted.beyond_3_sigma,
                  v.odometry ? " on odometry" : "",
                  v.longest_unfixed_s, v.worst_recovery_m * 1e3,
                  v.counters.count("track.outlier") ? v.counters.at("track.outlier") : 0, v.measured.meanNees());
      o.rmse_m = std::max(o.rmse_m, v.measured.positionRmse());
      o.worst_coasted_m = std::max(o.worst_coasted_m, v.coasted.max_position_m);
      o.coasted_sigmas = std::max(o.coasted_sigmas, v.coasted.max_position_sigmas);
      // A coasted pose is as far off as its covariance says. With an honest covariance some lie beyond 3σ:
      // 0.27% where one axis dominates (along the odometry's heading), more along one coast, whose drift
      // is a random walk (the worst of a walk's 75 steps is past 3σ of its own spread far more often
      // than one step is). At most 5% of a vehicle's coasted poses (at least one) may, none beyond 5σ.
      EXPECT_LE(v.coasted.max_position_sigmas, 5.0) << site.name << " " << v.id << ": a coasted pose";
      EXPECT_LE(v.coasted.beyond_3_sigma, std::max(1, v.coasted.count / 20)) << site.name << " " << v.id;
      nees_sum += v.measured.sum_nees;
      nees_count += v.measured.nees_count;
      EXPECT_GT(v.measured.count, 0) << site.name << " " << v.id;
      EXPECT_LE(v.measured.positionRmse(), 0.02) << site.name << " " << v.id;
    }
    std::fflush(stdout);
    o.nees = nees_count ? nees_sum / nees_count : 0;
    EXPECT_LE(o.worst_position_m, 0.10) << site.name << ": " << figures.worst_where;
    EXPECT_LE(o.worst_rotation_deg, 2.0) << site.name;
    EXPECT_LE(o.worst_target_m, 0.03) << site.name;
    outcomes.push_back(o);
  }
  std::printf("%s seeds %d-%d:\n", scenario::toString(kind), first, last);
  printDistribution("worst pose (any stream)", outcomes, &SeedOutcome::worst_position_m, 1e3, "mm");
  printDistribution("worst rotation", outcomes, &SeedOutcome::worst_rotation_deg, 1, "deg");
  printDistribution("position RMSE (worst vehicle)", outcomes, &SeedOutcome::rmse_m, 1e3, "mm");
  printDistribution("worst chained target", outcomes, &SeedOutcome::worst_target_m, 1e3, "mm");
  printDistribution("worst coasted pose", outcomes, &SeedOutcome::worst_coasted_m, 1e3, "mm");
  printDistribution("worst coasted pose in its sigma", outcomes, &SeedOutcome::coasted_sigmas, 1, "");
  printDistribution("mean NEES (x, y, yaw)", outcomes, &SeedOutcome::nees, 1, "");
  printDistribution("mean chained-target NEES (6)", outcomes, &SeedOutcome::target_nees, 1, "");
  printDistribution("worst fused-map target", outcomes, &SeedOutcome::fused_target_m, 1e3, "mm");
  printDistribution("mean fused-map NEES (6)", outcomes, &SeedOutcome::fused_nees, 1, "");
  printDistribution("fused-map conflicts", outcomes, &SeedOutcome::fused_conflicts, 1, "");
}

TEST(GeneratedScenarios, AislesMeetTheBoundsOnEverySeed) { playGroundSeeds(scenario::GeneratedKind::kAisle); }

TEST(GeneratedScenarios, FleetsMeetTheBoundsOnEverySeed) { playGroundSeeds(scenario::GeneratedKind::kFleet); }

TEST(GeneratedScenarios, MothershipsSteerEveryDroneToItsDesiredPose) {
  // Every pose the fusion core publishes (drones' and the mothership's) within 10 cm and 2 deg of the
  // truth, every drone ending within 2 cm of its desired position.
  const auto [first, last] = seedRange();
  std::vector<SeedOutcome> outcomes;
  for (int seed = first; seed <= last; ++seed) {
    const scenario::Scenario site = siteFor(scenario::GeneratedKind::kMothership, seed);
    const auto figures = testing::replayMothership(site);
    SeedOutcome o;
    o.seed = seed;
    const auto& m = figures.mothership;
    std::printf("%s: %d frames; mothership %d poses, worst %.2f mm %.3f deg, NEES %.1f\n", site.name.c_str(),
                figures.frames, m.count, m.max_position_m * 1e3, m.max_rotation_rad * kRadToDeg, m.meanNees());
    EXPECT_GT(m.count, figures.frames / 2) << site.name;
    o.worst_position_m = m.max_position_m;
    o.worst_rotation_deg = m.max_rotation_rad * kRadToDeg;
    double nees = m.sum_nees;
    int nees_count = m.count;
    for (const auto& d : figures.drones) {
      std::printf("  %s: %d tracked, %d lost, %d ambiguous; %d poses, worst %.2f mm %.3f deg, NEES %.1f; ends %.2f mm "
                  "%.3f deg from its desired pose; NEES e_v %.2f (3 dof), e_w yaw %.2f (1 dof)\n",
                  d.id.c_str(), d.tracked, d.lost, d.ambiguous, d.poses.count, d.poses.max_position_m * 1e3,
                  d.poses.max_rotation_rad * kRadToDeg, d.poses.meanNees(), d.end_position_m * 1e3,
                  d.end_rotation_rad * kRadToDeg, d.errors.meanV(), d.errors.meanW());
      o.worst_position_m = std::max(o.worst_position_m, d.poses.max_position_m);
      o.worst_rotation_deg = std::max(o.worst_rotation_deg, d.poses.max_rotation_rad * kRadToDeg);
      o.worst_target_m = std::max(o.worst_target_m, d.end_position_m);  // here: the worst drone's end
      nees += d.poses.sum_nees;
      nees_count += d.poses.count;
      EXPECT_LE(d.end_position_m, 0.02) << site.name << " " << d.id;
      EXPECT_GT(d.poses.count, 0) << site.name << " " << d.id;
    }
    o.nees = nees_count ? nees / nees_count : 0;
    std::fflush(stdout);
    EXPECT_LE(o.worst_position_m, 0.10) << site.name;
    EXPECT_LE(o.worst_rotation_deg, 2.0) << site.name;
    outcomes.push_back(o);
  }
  std::printf("mothership seeds %d-%d:\n", first, last);
  printDistribution("worst pose", outcomes, &SeedOutcome::worst_position_m, 1e3, "mm");
  printDistribution("worst rotation", outcomes, &SeedOutcome::worst_rotation_deg, 1, "deg");
  printDistribution("worst drone's end", outcomes, &SeedOutcome::worst_target_m, 1e3, "mm");
  printDistribution("mean NEES (6 dof)", outcomes, &SeedOutcome::nees, 1, "");
}

}  // namespace
}  // namespace daisy::services::fusion
