/// Layouts nobody tuned daisy for: scenarios drawn by `daisy scenario generate` (scenario/generator.hpp),
/// played in-process through the services' cores (ground_replay.hpp), and the goals asserted for every
/// seed: no pose published as measured more than 10 cm or 2 deg from the truth, the primary's position
/// RMSE <= 2 cm, every target that is not surveyed and was seen at least 5 times chained within 3 cm.
/// Coasted poses are reported with their worst error. DAISY_GENERATED_SEEDS=FIRST-LAST picks the seeds
/// (default 1-10; the `long` test runs 1-200); the distribution over the seeds is printed at the end.
/// DAISY_SCENARIO_FILE=FILE plays that file instead.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "ground_replay.hpp"
#include "scenario/generator.hpp"
#include "scenario/loader.hpp"

namespace daisy::services::fusion {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

std::pair<int, int> seedRange() {
  int first = 1, last = 10;
  if (const char* s = std::getenv("DAISY_GENERATED_SEEDS")) std::sscanf(s, "%d-%d", &first, &last);
  return {first, std::max(first, last)};
}

struct SeedOutcome {
  int seed = 0;
  double worst_position_m = 0, worst_rotation_deg = 0, rmse_m = 0, worst_target_m = 0, worst_coasted_m = 0;
  double nees = 0;
};

void printDistribution(const char* what, std::vector<SeedOutcome> outcomes, double SeedOutcome::*field, double scale,
                       const char* unit) {
  if (outcomes.empty()) return;
  std::sort(outcomes.begin(), outcomes.end(), [&](const auto& a, const auto& b) { return a.*field < b.*field; });
  std::printf("  %-26s median %8.2f %s, worst %8.2f %s (seed %d)\n", what, outcomes[outcomes.size() / 2].*field * scale,
              unit, outcomes.back().*field * scale, unit, outcomes.back().seed);
}

TEST(GeneratedScenarios, AislesMeetTheBoundsOnEverySeed) {
  const auto [first, last] = seedRange();
  std::vector<SeedOutcome> outcomes;
  const char* file = std::getenv("DAISY_SCENARIO_FILE");  // one scenario file instead of the seeds
  for (int seed = first; seed <= (file ? first : last); ++seed) {
    const scenario::Scenario site = file ? *scenario::loadScenario(file).scenario
                                         : scenario::generateScenario(scenario::GeneratedKind::kAisle, static_cast<std::uint64_t>(seed));
    const auto figures = testing::replayGround(site, Estimator::kRig);
    SeedOutcome o;
    o.seed = seed;
    o.worst_position_m = figures.worst_position_m;
    o.worst_rotation_deg = figures.worst_rotation_rad * kRadToDeg;
    const auto& v = figures.vehicles.at(0);
    o.rmse_m = v.measured.positionRmse();
    o.worst_coasted_m = v.coasted.max_position_m;
    o.nees = v.measured.meanNees();
    int chained = 0, unchained = 0;
    for (const auto& t : figures.targets) {
      if (t.surveyed || t.sightings < 5) continue;
      const bool ok = t.status == mapping::TargetStatus::kChained || t.status == mapping::TargetStatus::kCalibrated;
      chained += ok;
      unchained += !ok;
      if (ok) o.worst_target_m = std::max(o.worst_target_m, t.error_m);
      EXPECT_TRUE(ok) << site.name << ": " << t.id << " seen " << t.sightings << " times is " << mapping::toString(t.status);
    }
    std::printf("%s: %d frames, %d measured poses (of %d instants), RMSE %.2f mm, worst %.2f mm %.3f deg (%s), "
                "rig stream worst %.2f mm, seed stream worst %.2f mm, coasted %d worst %.1f mm, targets %d chained "
                "(%d not) worst %.2f mm, NEES %.2f; gated %d\n",
                site.name.c_str(), figures.frames, v.measured.count, v.instants, o.rmse_m * 1e3,
                o.worst_position_m * 1e3, o.worst_rotation_deg, figures.worst_where.c_str(), v.rig.max_position_m * 1e3,
                v.seed.max_position_m * 1e3, v.coasted.count, o.worst_coasted_m * 1e3, chained, unchained,
                o.worst_target_m * 1e3, o.nees,
                v.counters.count("track.outlier") ? v.counters.at("track.outlier") : 0);
    std::fflush(stdout);
    const double measured_worst = std::max({v.measured.max_position_m, v.rig.max_position_m, v.seed.max_position_m});
    const double measured_worst_rot =
        std::max({v.measured.max_rotation_rad, v.rig.max_rotation_rad, v.seed.max_rotation_rad}) * kRadToDeg;
    EXPECT_LE(measured_worst, 0.10) << site.name;
    EXPECT_LE(measured_worst_rot, 2.0) << site.name;
    EXPECT_LE(o.rmse_m, 0.02) << site.name;
    EXPECT_LE(o.worst_target_m, 0.03) << site.name;
    EXPECT_GT(v.measured.count, 0) << site.name;
    outcomes.push_back(o);
  }
  std::printf("aisle seeds %d-%d:\n", first, last);
  printDistribution("worst pose (any stream)", outcomes, &SeedOutcome::worst_position_m, 1e3, "mm");
  printDistribution("worst rotation", outcomes, &SeedOutcome::worst_rotation_deg, 1, "deg");
  printDistribution("position RMSE", outcomes, &SeedOutcome::rmse_m, 1e3, "mm");
  printDistribution("worst chained target", outcomes, &SeedOutcome::worst_target_m, 1e3, "mm");
  printDistribution("worst coasted pose", outcomes, &SeedOutcome::worst_coasted_m, 1e3, "mm");
  printDistribution("mean NEES (x, y, yaw)", outcomes, &SeedOutcome::nees, 1, "");
}

}  // namespace
}  // namespace daisy::services::fusion
