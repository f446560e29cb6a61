/// A stretch of aisle without targets (deploy/scenarios/greenhouse-gap.json: 3.2 s there and 3.2 s back
/// with no whole tag in view), played in-process through the services' cores (ground_replay.hpp) with
/// the robot's wheel odometry and without it. With odometry the pose coasts through the whole stretch,
/// every instant publishes a pose, no coasted pose is further off than 3σ of its own covariance or than
/// 10 cm, and the first measured pose after the stretch corrects it by little; without, the coast ends
/// after TrackOptions::max_coast_ns and the robot has no pose until a tag is in view again.

#include <gtest/gtest.h>

#include <cstdio>

#include "ground_replay.hpp"

namespace daisy::services::fusion {
namespace {

using testing::replayGround;
using testing::VehicleFigures;

VehicleFigures playGap(bool with_odometry) {
  scenario::Scenario site = testing::loadOrDie("greenhouse-gap.json");
  if (with_odometry) {
    if (!site.vehicles.at(0).odometry) site.vehicles.at(0).odometry = scenario::WheelOdometry{};
  } else {
    site.vehicles.at(0).odometry.reset();
  }
  const auto figures = replayGround(site, Estimator::kRig);
  const VehicleFigures& v = figures.vehicles.at(0);
  std::printf("greenhouse-gap %s odometry: %d instants, %d measured (RMSE %.2f mm), %d coasted (worst %.1f mm, "
              "%.2f sigma), %d without a pose; longest without a measured pose %.2f s, worst recovery %.1f mm\n",
              with_odometry ? "with" : "without", v.instants, v.measured.count, v.measured.positionRmse() * 1e3,
              v.coasted.count, v.coasted.max_position_m * 1e3, v.coasted.max_position_sigmas,
              v.instants - v.measured.count - v.coasted.count, v.longest_unfixed_s, v.worst_recovery_m * 1e3);
  EXPECT_LE(v.measured.positionRmse(), 0.02);
  EXPECT_LE(v.measured.max_position_m, 0.10);
  return v;
}

TEST(DropoutReplay, OnOdometryThePoseCoastsThroughAStretchWithoutTargets) {
  const VehicleFigures with = playGap(true);
  EXPECT_EQ(with.instants - with.measured.count - with.coasted.count, 0) << "an instant without a pose";
  EXPECT_GE(with.longest_unfixed_s, 3.0);
  EXPECT_LE(with.coasted.max_position_sigmas, 3.0);
  EXPECT_LE(with.coasted.max_position_m, 0.10);
  EXPECT_LE(with.worst_recovery_m, 0.05);

  const VehicleFigures without = playGap(false);
  EXPECT_GT(without.instants - without.measured.count - without.coasted.count, 100);
  EXPECT_GE(without.longest_unfixed_s, 3.0);
  EXPECT_LE(without.coasted.count, 2 * 31) << "coasts of at most 1 s at 30 Hz, there and back";
  EXPECT_LE(without.coasted.max_position_sigmas, 3.0);
}

}  // namespace
}  // namespace daisy::services::fusion
