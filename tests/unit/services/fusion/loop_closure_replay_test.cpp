/// Loop closure on the longest chain: generated long aisles (30 overhead tags, only the first surveyed,
/// scenario/generator.hpp kLongAisle) driven there and back, played in-process through the services'
/// cores (ground_replay.hpp) twice, without and with the pose graph (localization/loop_closure.hpp).
/// Asserted per seed: the worst chained-target error with the optimisation is at most half of that
/// without (or under 1 mm, where the chain has not drifted); with it, every chained target within 3 cm
/// and their mean NEES over six axes no more than that of a χ²₆ (the covariance is not overconfident).
/// Both figures are printed. The long aisles' images have a real camera's effects (scenario/generator.hpp).
/// DAISY_LOOP_SEEDS=FIRST-LAST picks the seeds (default 1-2; the `long` test runs 1-20).

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "ground_replay.hpp"
#include "scenario/generator.hpp"

namespace daisy::services::fusion {
namespace {

/// Every other frame: the comparison is on the same frames, and a camera effects' frame costs several
/// plain ones.
constexpr int kStride = 2;
constexpr double kNoDriftM = 0.001;

struct ChainFigures {
  double worst_m = 0, mean_nees = 0;
  int targets = 0;
  std::string worst_id;
};

/// The chained (not surveyed) targets the vehicle estimated.
ChainFigures chainOf(const testing::ReplayFigures& figures) {
  ChainFigures out;
  double nees = 0;
  for (const auto& t : figures.targets) {
    if (t.surveyed || t.status == mapping::TargetStatus::kUnknown) continue;
    ++out.targets;
    nees += t.nees;
    if (t.error_m > out.worst_m) {
      out.worst_m = t.error_m;
      out.worst_id = t.id;
    }
  }
  out.mean_nees = out.targets ? nees / out.targets : 0;
  return out;
}

TEST(LoopClosureReplay, HalvesTheWorstChainedTargetErrorOnLongAisles) {
  int first = 1, last = 2;
  if (const char* s = std::getenv("DAISY_LOOP_SEEDS")) std::sscanf(s, "%d-%d", &first, &last);
  for (int seed = first; seed <= last; ++seed) {
    const scenario::Scenario site = scenario::generateScenario(scenario::GeneratedKind::kLongAisle, seed);
    localization::LoopClosureOptions off;
    off.enabled = false;
    const auto without = testing::replayGround(site, Estimator::kRig, kStride, off);
    const auto with = testing::replayGround(site, Estimator::kRig, kStride);
    const ChainFigures a = chainOf(without), b = chainOf(with);
    const testing::VehicleFigures& v = with.vehicles.at(0);
    std::printf("long-aisle-%d: %d chained targets; worst without loop closure %.1f mm (%s, mean NEES %.2f), "
                "with %.1f mm (%s, mean NEES %.2f): ratio %.2f; %d loop closures, longest %.0f ms; position RMSE "
                "%.1f mm without, %.1f mm with\n",
                seed, b.targets, a.worst_m * 1e3, a.worst_id.c_str(), a.mean_nees, b.worst_m * 1e3, b.worst_id.c_str(),
                b.mean_nees, b.worst_m / a.worst_m, v.loop_closures, v.longest_loop_closure_s * 1e3,
                without.vehicles.at(0).measured.positionRmse() * 1e3, v.measured.positionRmse() * 1e3);
    EXPECT_GE(a.targets, 10) << "seed " << seed << ": the chain is not long";
    EXPECT_EQ(b.targets, a.targets) << "seed " << seed;
    EXPECT_GE(v.loop_closures, 1) << "seed " << seed;
    // Below a millimetre the chain has not drifted: the renderer's own precision, nothing to halve.
    EXPECT_LE(b.worst_m, std::max(0.5 * a.worst_m, kNoDriftM)) << "seed " << seed;
    EXPECT_LE(b.worst_m, 0.03) << "seed " << seed;
    EXPECT_LE(b.mean_nees, 6.0) << "seed " << seed;
  }
}

}  // namespace
}  // namespace daisy::services::fusion
