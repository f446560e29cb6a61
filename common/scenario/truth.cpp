#include "scenario/truth.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "geometry/target_corners.hpp"

namespace daisy::scenario {
namespace {

/// True where OpenCV's radial distortion r -> r (1 + k1 r^2 + k2 r^4 + k3 r^6) still increases with r;
/// beyond that radius the model folds points from outside the field of view back into the image.
bool radialMonotonic(const geometry::CameraModel& camera, const Eigen::Vector2d& normalized) {
  const double k1 = camera.distortion[0], k2 = camera.distortion[1], k3 = camera.distortion[4];
  const double r2 = normalized.squaredNorm();
  return 1 + r2 * (3 * k1 + r2 * (5 * k2 + r2 * 7 * k3)) > 0;
}

}  // namespace

Pose vehiclePoseAt(const Vehicle& vehicle, double t_s) {
  const auto& trajectory = vehicle.trajectory;
  assert(!trajectory.empty() && "vehiclePoseAt needs a validated vehicle");
  // Segment [i, i + 1] containing t_s, with a in [0, 1]; clamped outside the trajectory.
  std::size_t i = 0;
  double a = 0;
  if (t_s >= trajectory.back().t_s) {
    i = trajectory.size() - 1;
  } else if (t_s > trajectory.front().t_s) {
    while (trajectory[i + 1].t_s <= t_s) ++i;
    a = (t_s - trajectory[i].t_s) / (trajectory[i + 1].t_s - trajectory[i].t_s);
  }
  const Waypoint& w0 = trajectory[i];
  const Waypoint& w1 = trajectory[std::min(i + 1, trajectory.size() - 1)];
  Pose T_G_V = Pose::Identity();
  T_G_V.translation() = (1 - a) * w0.position_G + a * w1.position_G;
  if (w0.yaw_rad && w1.yaw_rad) {
    const double yaw = (1 - a) * *w0.yaw_rad + a * *w1.yaw_rad;
    T_G_V.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  } else {
    assert(w0.q_G_V && w1.q_G_V && "a trajectory uses yaw or quaternions throughout");
    T_G_V.linear() = w0.q_G_V->slerp(a, *w1.q_G_V).toRotationMatrix();
  }
  return T_G_V;
}

Pose cameraPoseAt(const Vehicle& vehicle, const Camera& camera, double t_s) {
  return vehiclePoseAt(vehicle, t_s) * camera.T_V_C;
}

std::array<Eigen::Vector3d, 4> targetCornersInTarget(const Target& target) {
  return geometry::targetCorners(target.width_m, target.height_m);
}

std::array<Eigen::Vector3d, 4> targetCornersInG(const Target& target) {
  auto corners = targetCornersInTarget(target);
  for (auto& corner : corners) corner = target.T_G_T * corner;
  return corners;
}

TargetInImage projectTarget(const geometry::CameraModel& camera, const Pose& T_G_C, const Target& target,
                            std::size_t target_index) {
  TargetInImage out;
  out.target_index = target_index;
  out.target_id = target.id;
  const Pose T_C_T = T_G_C.inverse() * target.T_G_T;
  // The camera centre in T: in front of the printed face when its z is positive.
  out.facing = (T_C_T.inverse().translation().z() > 0);
  const auto corners_T = targetCornersInTarget(target);
  out.in_front = true;
  out.inside_image = true;
  for (std::size_t i = 0; i < 4; ++i) {
    const Eigen::Vector3d p_C = T_C_T * corners_T[i];
    if (!(p_C.z() > 0) || !radialMonotonic(camera, p_C.head<2>() / p_C.z())) {
      out.in_front = false;
      out.corners_px[i].setConstant(std::nan(""));
      continue;
    }
    out.corners_px[i] = camera.pixelOf(p_C.head<2>() / p_C.z());
    const Eigen::Vector2d& c = out.corners_px[i];
    if (!(c.x() >= -0.5 && c.x() <= camera.width_px - 0.5 && c.y() >= -0.5 &&
          c.y() <= camera.height_px - 0.5))
      out.inside_image = false;
  }
  if (!out.in_front) {
    out.inside_image = false;
    return out;
  }
  out.min_side_px = (out.corners_px[0] - out.corners_px[3]).norm();
  for (std::size_t i = 0; i < 3; ++i)
    out.min_side_px = std::min(out.min_side_px, (out.corners_px[i + 1] - out.corners_px[i]).norm());
  return out;
}

std::vector<Target> targetsAt(const Scenario& scenario, double t_s) {
  std::vector<Target> targets = scenario.targets;
  for (Target& target : targets) {
    if (!target.mounted()) continue;
    for (const Vehicle& vehicle : scenario.vehicles)
      if (vehicle.id == target.mounted_on) target.T_G_T = vehiclePoseAt(vehicle, t_s) * target.T_V_T;
  }
  return targets;
}

Truth truthAt(const Scenario& scenario, double t_s) {
  Truth truth;
  truth.t_s = t_s;
  const std::vector<Target> targets = targetsAt(scenario, t_s);
  for (const Target& target : targets)
    truth.targets.push_back({target.id, target.T_G_T, targetCornersInG(target)});
  for (const Vehicle& vehicle : scenario.vehicles) {
    VehicleTruth vehicle_truth;
    vehicle_truth.vehicle_id = vehicle.id;
    vehicle_truth.T_G_V = vehiclePoseAt(vehicle, t_s);
    for (const Camera& camera : vehicle.cameras) {
      CameraTruth camera_truth;
      camera_truth.camera_id = camera.id;
      camera_truth.T_G_C = vehicle_truth.T_G_V * camera.T_V_C;
      for (std::size_t i = 0; i < targets.size(); ++i) {
        TargetInImage seen = projectTarget(camera.intrinsics, camera_truth.T_G_C, targets[i], i);
        if (!seen.in_front || !seen.facing) continue;
        double min_x = seen.corners_px[0].x(), max_x = min_x, min_y = seen.corners_px[0].y(), max_y = min_y;
        for (const auto& c : seen.corners_px) {
          min_x = std::min(min_x, c.x());
          max_x = std::max(max_x, c.x());
          min_y = std::min(min_y, c.y());
          max_y = std::max(max_y, c.y());
        }
        const auto& K = camera.intrinsics;
        if (max_x < -0.5 || min_x > K.width_px - 0.5 || max_y < -0.5 || min_y > K.height_px - 0.5) continue;
        camera_truth.targets.push_back(std::move(seen));
      }
      vehicle_truth.cameras.push_back(std::move(camera_truth));
    }
    truth.vehicles.push_back(std::move(vehicle_truth));
  }
  return truth;
}

}  // namespace daisy::scenario
