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

/// T_O_V of an odometry sample and its error against the true motion since the first tick.
double odometryError(const msg::Odometry& sample, const scenario::Vehicle& vehicle, double t_s) {
  const auto& q = sample.T_O_V.quaternion_wxyz;
  geometry::Pose T_O_V = geometry::Pose::Identity();
  T_O_V.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
  T_O_V.translation() = Eigen::Vector3d(sample.T_O_V.position_m.data());
  const geometry::Pose truth = scenario::vehiclePoseAt(vehicle, 0).inverse() * scenario::vehiclePoseAt(vehicle, t_s);
  return (T_O_V.translation() - truth.translation()).norm();
}

TEST(SimCore, PublishesWheelOdometryOfGroundVehiclesThatHaveIt) {
  auto s = withRates(30, 30);
  EXPECT_TRUE(SimCore(s, 1000).odometryAt(Tick{0, {}}).empty()) << "no odometry in the scenario";
  // Without noise the odometry is the true motion; with the default noise it drifts, by a few cm over
  // the aisle, and says how much it may in each sample's covariance.
  for (const bool noisy : {false, true}) {
    s.vehicles.at(0).odometry = scenario::WheelOdometry{};
    if (!noisy) *s.vehicles.at(0).odometry = {0, 0, 0, 0, 0, 0};
    SimCore core(s, 1000);
    TickSchedule schedule(s, 20.0);
    double worst = 0;
    int samples = 0;
    while (auto tick = schedule.next()) {
      core.truthAt(*tick);
      const auto odometry = core.odometryAt(*tick);
      ASSERT_EQ(odometry.size(), 1u);
      EXPECT_EQ(odometry[0].vehicle_id, runtime::stableId("wmr1"));
      EXPECT_EQ(odometry[0].stamp_ns, 1000 + tick->t_ns);
      EXPECT_EQ(odometry[0].covariance[0] > 0, noisy && tick->t_ns > 0);
      worst = std::max(worst, odometryError(odometry[0], s.vehicles[0], static_cast<double>(tick->t_ns) * 1e-9));
      ++samples;
    }
    EXPECT_EQ(samples, 601);
    if (noisy) {
      EXPECT_GT(worst, 1e-3);
      EXPECT_LT(worst, 0.3);
    } else {
      EXPECT_LT(worst, 1e-9);
    }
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

namespace daisy::sim {
namespace {

scenario::Scenario loadMothership() {
  auto loaded = scenario::loadScenario(std::string(DAISY_SCENARIO_DIR) + "/mothership.json");
  EXPECT_TRUE(loaded.ok()) << loaded.message();
  return *loaded.scenario;
}

const msg::SimTruth* truthOf(const std::vector<msg::SimTruth>& truths, const std::string& name) {
  for (const auto& t : truths)
    if (t.name == name) return &t;
  return nullptr;
}

Eigen::Vector3d positionOf(const msg::SimTruth& t) { return Eigen::Vector3d(t.T_G_E.position_m.data()); }

Tick tickAt(double t_s) { return Tick{static_cast<std::int64_t>(std::llround(t_s * 1e9)), {}}; }

TEST(SimCore, ACommandedDroneHoldsStillWithoutCommandsAndFliesTheLastOne) {
  const scenario::Scenario s = loadMothership();
  SimCore core(s, 0);
  const auto start = core.truthAt(tickAt(0));
  const Eigen::Vector3d p0 = positionOf(*truthOf(start, "uav1"));
  EXPECT_EQ(truthOf(start, "uav1")->kind, msg::EntityKind::kUav);
  EXPECT_LT((positionOf(*truthOf(core.truthAt(tickAt(1.0)), "uav1")) - p0).norm(), 1e-12);

  // 0.2 m/s along the target's x and a yaw rate of 0.1 rad/s, from t = 1 s: a level arc.
  msg::VelocityCommand c;
  c.uav_id = runtime::stableId("uav1");
  c.mode = msg::CommandMode::kSteer;
  c.linear_mps = {0.2, 0, 0.05};
  c.angular_radps = {0.3, -0.2, 0.1};  // roll and pitch rates are not flown
  ASSERT_TRUE(core.command(c, 1.0));
  const auto later = core.truthAt(tickAt(1.4));
  const msg::SimTruth& d = *truthOf(later, "uav1");
  const Eigen::Quaterniond q(d.T_G_E.quaternion_wxyz[0], d.T_G_E.quaternion_wxyz[1], d.T_G_E.quaternion_wxyz[2],
                             d.T_G_E.quaternion_wxyz[3]);
  const Eigen::Vector3d z = q * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(z.z(), 1.0, 1e-12) << "the drone stays level";
  const double yaw0 = 35.0 * M_PI / 180;  // uav1 starts at 35 degrees
  const double yaw = std::atan2((q * Eigen::Vector3d::UnitX()).y(), (q * Eigen::Vector3d::UnitX()).x());
  EXPECT_NEAR(yaw, yaw0 + 0.1 * 0.4, 1e-9);
  // Exact arc of a constant body-frame velocity while turning.
  const double w = 0.1, dt = 0.4, v = 0.2;
  const Eigen::Vector3d expected =
      p0 + Eigen::Vector3d(v / w * (std::sin(yaw0 + w * dt) - std::sin(yaw0)), -v / w * (std::cos(yaw0 + w * dt) - std::cos(yaw0)),
                           0.05 * dt);
  EXPECT_LT((positionOf(d) - expected).norm(), 1e-9);
  // The carried target rides along: 5 cm above the drone.
  EXPECT_LT((positionOf(*truthOf(later, "uav1-tag")) - positionOf(d) - Eigen::Vector3d(0, 0, 0.05)).norm(), 1e-9);

  // A command older than the timeout is not flown any more.
  const Eigen::Vector3d p_timeout = positionOf(*truthOf(core.truthAt(tickAt(1.0 + SimVehicle::kCommandTimeout_s)), "uav1"));
  EXPECT_LT((positionOf(*truthOf(core.truthAt(tickAt(3.0)), "uav1")) - p_timeout).norm(), 1e-12);
}

TEST(SimCore, CommandsForUnknownOrScriptedVehiclesAreRefused) {
  const scenario::Scenario s = loadMothership();
  SimCore core(s, 0);
  msg::VelocityCommand c;
  c.uav_id = runtime::stableId("mothership");
  EXPECT_FALSE(core.command(c, 0.5));
  c.uav_id = 12345;
  EXPECT_FALSE(core.command(c, 0.5));
}

}  // namespace
}  // namespace daisy::sim
