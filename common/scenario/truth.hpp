#pragma once
/// Ground truth of a scenario at time t: vehicle and camera poses, target corners in G and in images.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "geometry/camera.hpp"
#include "scenario/scenario.hpp"

namespace daisy::scenario {

/// T_G_V at time t_s. Position is piecewise linear between waypoints; yaw is linear in the unwrapped
/// value (3 deg -> 180 deg turns +177 deg, 350 deg -> 10 deg turns -340 deg); quaternion waypoints are
/// slerped. Before the first waypoint and after the last the vehicle holds that waypoint's pose.
/// Precondition: a validated vehicle (at least one waypoint).
Pose vehiclePoseAt(const Vehicle& vehicle, double t_s);

/// T_G_C = T_G_V(t_s) * T_V_C.
Pose cameraPoseAt(const Vehicle& vehicle, const Camera& camera, double t_s);

/// The corners s_i in the target frame, in DESIGN.md's order (OpenCV's marker convention): corner 0 at
/// (-w/2, h/2, 0), then clockwise seen from the front: (w/2, h/2), (w/2, -h/2), (-w/2, -h/2).
std::array<Eigen::Vector3d, 4> targetCornersInTarget(const Target& target);

/// The corners in G: T_G_T * s_i.
std::array<Eigen::Vector3d, 4> targetCornersInG(const Target& target);

/// One target as seen by one camera.
struct TargetInImage {
  std::size_t target_index = 0;
  std::string target_id;
  /// Exact projections (distortion applied) in OpenCV's pixel convention: the centre of pixel
  /// (0, 0) is at (0.0, 0.0), so the image covers [-0.5, width - 0.5] x [-0.5, height - 0.5].
  /// Meaningful only for corners with in_front.
  std::array<Eigen::Vector2d, 4> corners_px;
  /// All four corners have z > 0 in C and lie where the distortion model is monotonic.
  bool in_front = false;
  /// The camera is on the printed side of the target plane.
  bool facing = false;
  /// All four corners lie inside the image.
  bool inside_image = false;
  /// Shortest side of the projected quadrilateral, pixels (0 unless in_front).
  double min_side_px = 0;
};

/// Projects one target into a camera at T_G_C.
TargetInImage projectTarget(const geometry::CameraModel& camera, const Pose& T_G_C, const Target& target,
                            std::size_t target_index = 0);

struct CameraTruth {
  std::string camera_id;
  Pose T_G_C = Pose::Identity();
  /// Targets in front of and facing the camera whose corner bounding box overlaps the image.
  std::vector<TargetInImage> targets;
};

struct VehicleTruth {
  std::string vehicle_id;
  Pose T_G_V = Pose::Identity();
  std::vector<CameraTruth> cameras;
};

struct TargetTruth {
  std::string target_id;
  Pose T_G_T = Pose::Identity();
  std::array<Eigen::Vector3d, 4> corners_G;
};

/// Everything true at time t_s, in the scenario's order of vehicles, cameras and targets.
struct Truth {
  double t_s = 0;
  std::vector<VehicleTruth> vehicles;
  std::vector<TargetTruth> targets;
};

/// The scenario's targets with those mounted on vehicles placed where their vehicle's trajectory has them
/// at t_s (a commanded vehicle stays at its first waypoint here: the simulator moves it).
std::vector<Target> targetsAt(const Scenario& scenario, double t_s);

Truth truthAt(const Scenario& scenario, double t_s);

}  // namespace daisy::scenario
