#pragma once
// Mothership scenes for the UAV tests: exact corners of the reference object and the drones seen by the
// mothership's camera (deploy/scenarios/mothership.json), an exact goal, random drone poses near their
// desired ones, and the errors of the UAV paper's definitions from the true geometry.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "fusion_test_support.hpp"
#include "geometry/uav_regulation.hpp"
#include "homography/uav_goal.hpp"
#include "runtime/ids.hpp"

namespace daisy::services::fusion::testing {

using geometry::Pose;

/// T * Rx(π): daisy's face-up target frame to the paper's.
inline Pose paperFrame(const Pose& T) {
  Pose flip = Pose::Identity();
  flip.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return T * flip;
}

/// e_v and e_ω, from the true geometry (the paper's definitions, eqs. (38)-(41)), of the drone carrying `tag`
/// at T_G_V against its desired pose, with the reference object at T_G_Fstar and I_R taken at the
/// scenario's reference_camera_pose.
inline geometry::uav::TrueRegulationError trueRegulationErrors(const scenario::Scenario& scenario,
                                                               const scenario::Target& tag, const Pose& T_G_V,
                                                               const Pose& desired, const Pose& T_G_Fstar) {
  const Pose T_IR_G = scenario.reference_camera_pose->inverse();
  const Eigen::Vector3d s = scenario::targetCornersInTarget(tag)[0];
  const Eigen::Vector3d s_1(s.x(), -s.y(), -s.z());  // Rx(π)ᵀ s
  return geometry::uav::regulationErrorFromGeometry(T_IR_G * paperFrame(T_G_V * tag.T_V_T),
                                                    T_IR_G * paperFrame(desired * tag.T_V_T),
                                                    T_IR_G * paperFrame(T_G_Fstar), s_1, s_1);
}

inline bool inView(const scenario::Target& target, const Pose& T_G_T, const geometry::CameraModel& camera,
                   const Pose& T_G_C) {
  scenario::Target placed = target;
  placed.T_G_T = T_G_T;
  const auto seen = scenario::projectTarget(camera, T_G_C, placed);
  return seen.in_front && seen.facing && seen.inside_image;
}

/// The exact corners of `target` placed at T_G_T, seen from T_G_C, with corner covariance sigma_px².
inline localization::TargetView observe(const scenario::Target& target, const Pose& T_G_T,
                                        const geometry::CameraModel& camera, const Pose& T_G_C, double sigma_px) {
  scenario::Target placed = target;
  placed.T_G_T = T_G_T;
  const auto seen = scenario::projectTarget(camera, T_G_C, placed);
  EXPECT_TRUE(seen.in_front && seen.facing && seen.inside_image) << target.id;
  localization::TargetView o;
  o.family = "apriltag36h11";
  o.code = static_cast<std::uint32_t>(target.code);
  o.target_id = targetIdOf(target);
  for (std::size_t k = 0; k < 4; ++k) {
    o.corners_px[k] = seen.corners_px[k];
    o.covariances_px2[k] = Eigen::Matrix2d::Identity() * sigma_px * sigma_px;
  }
  return o;
}

inline Pose levelPose(const Eigen::Vector3d& p, double yaw) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = p;
  return T;
}

struct MothershipSite {
  scenario::Scenario site = loadOrDie("mothership.json");
  const scenario::Vehicle& mothership() const { return site.vehicles.front(); }
  const scenario::Camera& camera() const { return mothership().cameras.front(); }
  const scenario::Target& reference() const { return site.targets.front(); }
  const scenario::Vehicle& drone(std::size_t i) const { return site.vehicles[1 + i]; }
  const scenario::Target& droneTarget(std::size_t i) const { return site.targets[1 + i]; }

  /// The a-priori image's corners, exact, with R*_r known as a scenario goal has it.
  homography::UavGoal goal(double sigma_px = 0.0) const {
    homography::UavGoal g;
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

  /// One image of the mothership's camera at scenario time t with every drone at a random level pose near
  /// its desired one and in view (T_G_V receives the drones' poses): exact corners, sigma 0.05 px.
  localization::FrameObservations randomFrame(double t, std::int64_t stamp_ns, std::mt19937& rng,
                                              std::vector<Pose>& T_G_V) const {
    std::uniform_real_distribution<double> u(-1, 1);
    const Pose T_G_C = scenario::cameraPoseAt(mothership(), camera(), t);
    localization::FrameObservations f;
    f.camera_id = runtime::stableId(camera().id);
    f.vehicle_id = runtime::stableId(mothership().id);
    f.stamp_ns = stamp_ns;
    f.targets.push_back(observe(reference(), reference().T_G_T, camera().intrinsics, T_G_C, 0.05));
    T_G_V.assign(3, Pose::Identity());
    for (std::size_t i = 0; i < 3; ++i) {
      const Pose& d = *drone(i).desired_pose;
      const double yaw = std::atan2(d.linear()(1, 0), d.linear()(0, 0));
      do {
        T_G_V[i] = levelPose(d.translation() + Eigen::Vector3d(0.4 * u(rng), 0.4 * u(rng), 0.3 * u(rng)), yaw + 0.6 * u(rng));
      } while (!inView(droneTarget(i), T_G_V[i] * droneTarget(i).T_V_T, camera().intrinsics, T_G_C));
      f.targets.push_back(observe(droneTarget(i), T_G_V[i] * droneTarget(i).T_V_T, camera().intrinsics, T_G_C, 0.05));
    }
    return f;
  }

  /// e_v and e_ω of drone i at T_G_V from the true geometry (the paper's definitions, eqs. (38)-(41)).
  geometry::uav::TrueRegulationError trueErrors(std::size_t i, const Pose& T_G_V) const {
    return trueRegulationErrors(site, droneTarget(i), T_G_V, *drone(i).desired_pose, reference().T_G_T);
  }
};

}  // namespace daisy::services::fusion::testing
