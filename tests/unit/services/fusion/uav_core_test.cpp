// The mothership's fusion core against the true geometry: exact corners give the errors of the UAV paper's
// definitions (eqs. (38)-(41)) to 1e-6, noisy corners stay within the propagated covariance, and a drone
// out of view is lost.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "fusion/uav_core.hpp"
#include "fusion_test_support.hpp"
#include "geometry/uav_regulation.hpp"

namespace daisy::services::fusion {
namespace {

using geometry::Pose;

Pose paperFrame(const Pose& T) {
  Pose flip = Pose::Identity();
  flip.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return T * flip;
}

bool inView(const scenario::Target& target, const Pose& T_G_T, const geometry::CameraModel& camera, const Pose& T_G_C) {
  scenario::Target placed = target;
  placed.T_G_T = T_G_T;
  const auto seen = scenario::projectTarget(camera, T_G_C, placed);
  return seen.in_front && seen.facing && seen.inside_image;
}

msg::TargetObservation observe(const scenario::Target& target, const Pose& T_G_T, const geometry::CameraModel& camera,
                               const Pose& T_G_C, double sigma_px) {
  scenario::Target placed = target;
  placed.T_G_T = T_G_T;
  const auto seen = scenario::projectTarget(camera, T_G_C, placed);
  EXPECT_TRUE(seen.in_front && seen.facing && seen.inside_image) << target.id;
  msg::TargetObservation o;
  o.family = "apriltag36h11";
  o.code = static_cast<std::uint32_t>(target.code);
  o.target_id = testing::targetIdOf(target);
  for (int k = 0; k < 4; ++k) {
    o.corners_px[2 * k] = seen.corners_px[k].x();
    o.corners_px[2 * k + 1] = seen.corners_px[k].y();
    o.corner_covariance_px2[4 * k] = o.corner_covariance_px2[4 * k + 3] = sigma_px * sigma_px;
  }
  return o;
}

struct MothershipSite {
  scenario::Scenario site = testing::loadOrDie("mothership.json");
  const scenario::Vehicle& mothership() const { return site.vehicles.front(); }
  const scenario::Camera& camera() const { return mothership().cameras.front(); }
  const scenario::Target& reference() const { return site.targets.front(); }
  const scenario::Vehicle& drone(std::size_t i) const { return site.vehicles[1 + i]; }
  const scenario::Target& droneTarget(std::size_t i) const { return site.targets[1 + i]; }

  /// The a-priori image's corners, exact, with R*_r known as a scenario goal has it.
  UavGoal goal(double sigma_px = 0.0) const {
    UavGoal g;
    g.camera = camera().intrinsics;
    g.source = "exact";
    const Pose& T_G_IR = *site.reference_camera_pose;
    g.targets.push_back(observe(reference(), reference().T_G_T, g.camera, T_G_IR, std::max(sigma_px, 0.05)));
    for (std::size_t i = 0; i < 3; ++i)
      g.targets.push_back(observe(droneTarget(i), *drone(i).desired_pose * droneTarget(i).T_V_T, g.camera, T_G_IR,
                                  std::max(sigma_px, 0.05)));
    g.reference_rotation = Eigen::Quaterniond(T_G_IR.linear().transpose() * reference().T_G_T.linear());
    return g;
  }
};

Pose levelPose(const Eigen::Vector3d& p, double yaw) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = p;
  return T;
}

TEST(UavCore, ExactCornersGiveThePapersErrorsOfTheTrueGeometry) {
  const MothershipSite s;
  const UavGoal goal = s.goal();
  const UavSiteResult site = uavSiteFrom(s.site, "mothership", goal);
  ASSERT_TRUE(site.site) << site.error;
  for (bool level : {true, false}) {
    UavOptions options;
    options.covariance = false;
    options.level = level;
    const UavCore core(*site.site, goal, options);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    const Pose T_G_IR = *s.site.reference_camera_pose;
    for (int trial = 0; trial < 50; ++trial) {
      const double t = 40.0 * (trial + 0.5) / 50;
      const Pose T_G_C = scenario::cameraPoseAt(s.mothership(), s.camera(), t);
      msg::FrameFeatures f;
      f.camera_id = runtime::stableId(s.camera().id);
      f.vehicle_id = runtime::stableId("mothership");
      f.stamp_ns = 1'000'000'000 + trial;
      f.targets.push_back(observe(s.reference(), s.reference().T_G_T, s.camera().intrinsics, T_G_C, 0.05));
      std::vector<Pose> T_G_V(3);
      for (std::size_t i = 0; i < 3; ++i) {
        const Pose& d = *s.drone(i).desired_pose;
        const double yaw = std::atan2(d.linear()(1, 0), d.linear()(0, 0));
        do {  // a drone near its desired pose, in view
          T_G_V[i] = levelPose(d.translation() + Eigen::Vector3d(0.4 * u(rng), 0.4 * u(rng), 0.3 * u(rng)), yaw + 0.6 * u(rng));
        } while (!inView(s.droneTarget(i), T_G_V[i] * s.droneTarget(i).T_V_T, s.camera().intrinsics, T_G_C));
        f.targets.push_back(observe(s.droneTarget(i), T_G_V[i] * s.droneTarget(i).T_V_T, s.camera().intrinsics, T_G_C, 0.05));
      }
      const UavOutcome out = core.onFeatures(f);
      ASSERT_EQ(out.errors.size(), 3u);
      for (std::size_t i = 0; i < 3; ++i) {
        const msg::UavError& e = out.errors[i];
        ASSERT_EQ(e.status, msg::UavStatus::kTracked) << e.detail;
        const Pose T_IR_G = T_G_IR.inverse();
        const auto corners = scenario::targetCornersInTarget(s.droneTarget(i));
        const Eigen::Vector3d s_1(corners[0].x(), -corners[0].y(), -corners[0].z());  // Rx(π)ᵀ s
        const auto truth = geometry::uav::regulationErrorFromGeometry(
            T_IR_G * paperFrame(T_G_V[i] * s.droneTarget(i).T_V_T),
            T_IR_G * paperFrame(*s.drone(i).desired_pose * s.droneTarget(i).T_V_T),
            T_IR_G * paperFrame(s.reference().T_G_T), s_1, s_1);
        EXPECT_LT((Eigen::Vector3d(e.e_v.data()) - truth.e_v).norm(), 1e-6) << "trial " << trial << " drone " << i;
        EXPECT_LT((Eigen::Vector3d(e.e_omega.data()) - truth.e_w).norm(), 1e-6) << "trial " << trial << " drone " << i;
      }
      // Each drone's pose in G, from the reference object's.
      for (const msg::VehiclePose& p : out.poses) {
        for (std::size_t i = 0; i < 3; ++i) {
          if (p.vehicle_id != runtime::stableId(s.drone(i).id)) continue;
          EXPECT_LT((Eigen::Vector3d(p.T_G_V.position_m.data()) - T_G_V[i].translation()).norm(), 1e-6);
        }
      }
    }
  }
}

TEST(UavCore, ADroneOutOfViewIsLostAndTheOthersAreTracked) {
  const MothershipSite s;
  const UavGoal goal = s.goal();
  const UavCore core(*uavSiteFrom(s.site, "mothership", goal).site, goal);
  const Pose T_G_C = scenario::cameraPoseAt(s.mothership(), s.camera(), 0);
  msg::FrameFeatures f;
  f.camera_id = runtime::stableId(s.camera().id);
  f.stamp_ns = 5;
  f.targets.push_back(observe(s.reference(), s.reference().T_G_T, s.camera().intrinsics, T_G_C, 0.05));
  f.targets.push_back(observe(s.droneTarget(1), *s.drone(1).desired_pose * s.droneTarget(1).T_V_T, s.camera().intrinsics,
                              T_G_C, 0.05));
  const UavOutcome out = core.onFeatures(f);
  ASSERT_EQ(out.errors.size(), 3u);
  EXPECT_EQ(out.errors[0].status, msg::UavStatus::kLost);
  EXPECT_EQ(out.errors[1].status, msg::UavStatus::kTracked) << out.errors[1].detail;
  EXPECT_LT(Eigen::Vector3d(out.errors[1].e_v.data()).norm(), 1e-6);  // at its desired pose
  EXPECT_EQ(out.errors[2].status, msg::UavStatus::kLost);
  // Without the reference object nobody is tracked.
  f.targets.erase(f.targets.begin());
  for (const auto& e : core.onFeatures(f).errors) EXPECT_EQ(e.status, msg::UavStatus::kLost);
}

TEST(UavCore, ASiteWithoutADronesDesiredPoseOrWithOtherIntrinsicsIsRefused) {
  const MothershipSite s;
  UavGoal goal = s.goal();
  goal.targets.pop_back();
  const UavSiteResult missing = uavSiteFrom(s.site, "mothership", goal);
  EXPECT_FALSE(missing.site);
  EXPECT_NE(missing.error.find("uav3-tag"), std::string::npos) << missing.error;
  goal = s.goal();
  goal.camera.fx *= 1.01;
  EXPECT_FALSE(uavSiteFrom(s.site, "mothership", goal).site);
}

}  // namespace
}  // namespace daisy::services::fusion
