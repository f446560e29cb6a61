#pragma once
/// What a mothership knows of its drones and of the reference object (the UAV paper, seeds/001), from the
/// scenario: shared by the homography service (which pairs each drone's corners with the reference
/// object's, now and in the goal) and the fusion service (which turns them into errors and poses).

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "geometry/camera.hpp"
#include "scenario/scenario.hpp"

namespace daisy::localization {

struct UavDrone {
  std::string name;
  std::uint64_t uav_id = 0;     ///< stableId(name)
  std::uint64_t target_id = 0;  ///< targetId of the target it carries
  geometry::Pose T_V_F = geometry::Pose::Identity();
};

struct UavSite {
  std::string mothership;
  std::string camera_name;
  std::uint64_t camera_id = 0;
  std::uint64_t mothership_id = 0;
  geometry::CameraModel camera;
  geometry::Pose T_V_C = geometry::Pose::Identity();  ///< the mothership's camera on the mothership
  std::string reference_name;
  std::uint64_t reference_id = 0;
  geometry::Pose T_G_Fstar = geometry::Pose::Identity();
  double target_width_m = 0, target_height_m = 0;  ///< F* and every F (the paper: s_1i = s_2i)
  std::vector<UavDrone> drones;
  /// The drone that carries `target_id`, or nullptr.
  const UavDrone* droneWithTarget(std::uint64_t target_id) const;
  const UavDrone* drone(std::uint64_t uav_id) const;
};

/// What the site needs to know of a goal (the a-priori image I_R): the camera that took it and the
/// targets found in it.
struct GoalContents {
  geometry::CameraModel camera;
  std::set<std::uint64_t> target_ids;
};

struct UavSiteResult {
  std::optional<UavSite> site;
  std::string error;
};

/// True when `vehicle` regulates drones: an air vehicle with a camera in a scenario where other vehicles
/// carry targets.
bool isMothership(const scenario::Scenario& scenario, const std::string& vehicle);

/// The mothership `vehicle`'s site: its first camera, the reference object (the surveyed fixed AprilTag,
/// which must be in the goal image when a goal is given) and every other vehicle carrying an AprilTag as a
/// drone. Fails, naming the problem, when the shapes differ, or with a goal when a drone's target or the
/// reference object is not in it or it was taken with other intrinsics than the camera's.
UavSiteResult uavSiteFrom(const scenario::Scenario& scenario, const std::string& vehicle,
                          const GoalContents* goal);

/// Rx(π): daisy's face-up target frame to the paper's (z into the target). The relations take the paper's
/// frames (DESIGN.md, "Where daisy reads the papers differently"); rotations go out in daisy's again.
Eigen::Matrix3d paperFrameFlip();

}  // namespace daisy::localization
