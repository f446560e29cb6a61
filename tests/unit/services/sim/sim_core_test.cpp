#include "sim/sim_core.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "runtime/ids.hpp"
#include "scenario/loader.hpp"
#include "scenario/truth.hpp"

namespace daisy::sim {
namespace {

scenario::Scenario loadAisle() {
  auto loaded = scenario::loadScenario(std::string(DAISY_SCENARIO_DIR) + "/aisle-a.json");
  EXPECT_TRUE(loaded.ok()) << loaded.message();
  return *loaded.scenario;
}

/// The aisle scenario with its two cameras at the given rates.
scenario::Scenario withRates(double fwd_hz, double rev_hz) {
  scenario::Scenario s = loadAisle();
  s.vehicles.at(0).cameras.at(0).rate_hz = fwd_hz;
  s.vehicles.at(0).cameras.at(1).rate_hz = rev_hz;
  return s;
}

std::vector<Tick> allTicks(TickSchedule schedule) {
  std::vector<Tick> ticks;
  while (auto tick = schedule.next()) ticks.push_back(*tick);
  return ticks;
}

TEST(TickSchedule, MergesCamerasWithCommensurateRates) {
  const auto s = withRates(30, 10);
  const auto ticks = allTicks(TickSchedule(s, 0.5));
  ASSERT_EQ(ticks.size(), 16u);  // k / 30 for k = 0..15, the end included
  int rev_frames = 0;
  for (std::size_t k = 0; k < ticks.size(); ++k) {
    EXPECT_EQ(ticks[k].t_ns, std::llround(static_cast<double>(k) * 1e9 / 30.0));
    ASSERT_FALSE(ticks[k].due.empty());
    EXPECT_EQ(ticks[k].due[0], (CameraRef{0, 0}));
    const bool rev_due = ticks[k].due.size() == 2;
    EXPECT_EQ(rev_due, k % 3 == 0) << "tick " << k;
    if (rev_due) {
      EXPECT_EQ(ticks[k].due[1], (CameraRef{0, 1}));
      ++rev_frames;
    }
  }
  EXPECT_EQ(rev_frames, 6);
}

TEST(TickSchedule, UnionOfIncommensurateRatesIsOrderedAndComplete) {
  const auto s = withRates(30, 25);
  const auto ticks = allTicks(TickSchedule(s, 1.0));
  // 31 + 26 frames, of which t = 0, 0.2, ..., 1.0 (6) are shared.
  ASSERT_EQ(ticks.size(), 51u);
  std::size_t fwd = 0, rev = 0;
  for (std::size_t i = 0; i < ticks.size(); ++i) {
    if (i > 0) {
      EXPECT_GT(ticks[i].t_ns, ticks[i - 1].t_ns);
    }
    for (const auto& ref : ticks[i].due) (ref.camera_index == 0 ? fwd : rev)++;
  }
  EXPECT_EQ(fwd, 31u);
  EXPECT_EQ(rev, 26u);
  EXPECT_EQ(ticks.back().t_ns, 1'000'000'000);
}

TEST(TickSchedule, ZeroDurationGivesOneTickAtZero) {
  const auto ticks = allTicks(TickSchedule(withRates(30, 30), 0.0));
  ASSERT_EQ(ticks.size(), 1u);
  EXPECT_EQ(ticks[0].t_ns, 0);
  EXPECT_EQ(ticks[0].due.size(), 2u);
}

TEST(TickSchedule, CameraWithoutRateNeverTicks) {
  auto ticks = allTicks(TickSchedule(withRates(10, 0), 1.0));
  EXPECT_EQ(ticks.size(), 11u);
  for (const auto& t : ticks) EXPECT_EQ(t.due.size(), 1u);
  EXPECT_TRUE(allTicks(TickSchedule(withRates(0, 0), 1.0)).empty());
}

TEST(Sim, DefaultDurationIsTheLastWaypointOfTheLongestVehicle) {
  auto s = loadAisle();
  EXPECT_DOUBLE_EQ(lastWaypointTime(s), 20.0);
  auto second = s.vehicles[0];
  second.id = "wmr2";
  second.trajectory.back().t_s = 31.5;
  s.vehicles.push_back(second);
  EXPECT_DOUBLE_EQ(lastWaypointTime(s), 31.5);
}

TEST(SimCore, PublishesTargetsThenVehiclesThenDueCameras) {
  const auto s = withRates(30, 10);
  const std::int64_t epoch = 1'700'000'000'000'000'000;
  SimCore core(s, epoch);
  TickSchedule schedule(s, 1.0);
  schedule.next();
  const Tick tick = *schedule.next();  // t = 1/30: only the forward camera
  const auto truths = core.truthAt(tick);
  ASSERT_EQ(truths.size(), s.targets.size() + 1 + 1);
  for (std::size_t i = 0; i < s.targets.size(); ++i) {
    EXPECT_EQ(truths[i].kind, msg::EntityKind::kTarget);
    EXPECT_EQ(truths[i].name, s.targets[i].id);
    EXPECT_EQ(truths[i].entity_id, runtime::stableId(s.targets[i].id));
  }
  const auto& vehicle = truths[s.targets.size()];
  EXPECT_EQ(vehicle.kind, msg::EntityKind::kVehicle);
  EXPECT_EQ(vehicle.name, "wmr1");
  const auto& camera = truths.back();
  EXPECT_EQ(camera.kind, msg::EntityKind::kCamera);
  EXPECT_EQ(camera.name, "wmr1-fwd");
  for (const auto& t : truths) {
    EXPECT_EQ(t.stamp_ns, epoch + 33'333'333);
    EXPECT_EQ(t.source_id, runtime::stableId("sim"));
  }
}

TEST(SimCore, TruthPosesMatchTheScenarioTruth) {
  const auto s = withRates(30, 30);
  SimCore core(s, 1000);
  Tick tick{7'500'000'000, {CameraRef{0, 0}, CameraRef{0, 1}}};
  const auto truths = core.truthAt(tick);
  const double t_s = 7.5;
  auto position = [](const msg::SimTruth& m) {
    return Eigen::Vector3d(m.T_G_E.position_m[0], m.T_G_E.position_m[1], m.T_G_E.position_m[2]);
  };
  auto rotation = [](const msg::SimTruth& m) {
    const auto& q = m.T_G_E.quaternion_wxyz;
    return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
  };
  const std::size_t n_targets = s.targets.size();
  for (std::size_t i = 0; i < n_targets; ++i) {
    EXPECT_LT((position(truths[i]) - s.targets[i].T_G_T.translation()).norm(), 1e-12);
    EXPECT_LT((rotation(truths[i]) - s.targets[i].T_G_T.linear()).norm(), 1e-9);
  }
  const auto T_G_V = scenario::vehiclePoseAt(s.vehicles[0], t_s);
  EXPECT_LT((position(truths[n_targets]) - T_G_V.translation()).norm(), 1e-12);
  for (std::size_t c = 0; c < 2; ++c) {
    const auto T_G_C = scenario::cameraPoseAt(s.vehicles[0], s.vehicles[0].cameras[c], t_s);
    const auto& m = truths[n_targets + 1 + c];
    EXPECT_EQ(m.name, s.vehicles[0].cameras[c].id);
    EXPECT_LT((position(m) - T_G_C.translation()).norm(), 1e-12);
    EXPECT_LT((rotation(m) - T_G_C.linear()).norm(), 1e-9);
    EXPECT_GE(m.T_G_E.quaternion_wxyz[0], 0.0);
  }
}

TEST(SimCore, VelocitiesFollowTheTrajectory) {
  auto s = loadAisle();
  // Turn while driving: 90 degrees over the 20 s.
  s.vehicles[0].trajectory.back().yaw_rad = M_PI / 2;
  SimCore core(s, 1);
  const auto truths = core.truthAt(Tick{10'000'000'000, {CameraRef{0, 0}}});
  const auto& vehicle = truths[s.targets.size()];
  EXPECT_NEAR(vehicle.linear_velocity_mps[0], 6.5 / 20.0, 1e-9);
  EXPECT_NEAR(vehicle.linear_velocity_mps[1], 0.0, 1e-9);
  EXPECT_NEAR(vehicle.angular_velocity_radps[2], (M_PI / 2) / 20.0, 1e-6);
  // The forward camera is 0.15 m ahead: it also moves sideways with the turn.
  const auto& camera = truths.back();
  const Eigen::Vector3d lever_G = core.vehicles()[0].T_G_V().linear() * s.vehicles[0].cameras[0].T_V_C.translation();
  const Eigen::Vector3d expected = Eigen::Vector3d(6.5 / 20.0, 0, 0) + Eigen::Vector3d(0, 0, (M_PI / 2) / 20.0).cross(lever_G);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(camera.linear_velocity_mps[i], expected[i], 1e-6);
  // Targets stand still.
  EXPECT_EQ(truths[0].linear_velocity_mps, (std::array<double, 3>{0, 0, 0}));
}

TEST(SimCore, HoldsTheLastPoseAfterTheTrajectory) {
  const auto s = loadAisle();
  SimCore core(s, 1);
  const auto truths = core.truthAt(Tick{25'000'000'000, {}});
  const auto& vehicle = truths[s.targets.size()];
  EXPECT_NEAR(vehicle.T_G_E.position_m[0], 6.0, 1e-12);
  EXPECT_NEAR(vehicle.linear_velocity_mps[0], 0.0, 1e-12);
  EXPECT_EQ(truths.size(), s.targets.size() + 1);
}

}  // namespace
}  // namespace daisy::sim
