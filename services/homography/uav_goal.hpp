#pragma once
/// The mothership's goal: the a-priori image I_R of the UAV paper, kept as the features seen in it (the
/// reference object F* and every drone's target at its desired pose), with the camera that took it.
/// It comes from a scenario (rendered at reference_camera_pose with the drones at their desired poses,
/// then detected like any frame) or from a real goal image shown once; either way it is saved as a file
/// (JSON, format daisy-uav-goal/1, written atomically) that the homography service reads at start.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include "geometry/camera.hpp"
#include "localization/target_view.hpp"
#include "localization/uav_site.hpp"
#include "scenario/scenario.hpp"

namespace daisy::services::homography {

struct UavGoal {
  geometry::CameraModel camera;                  ///< intrinsics of I_R (corners are undistorted: ideal pinhole)
  std::vector<localization::TargetView> targets;  ///< every target found in I_R
  std::string source;                            ///< where it came from, for people
  /// R*_r, the reference object's rotation in I_R (daisy's target frame), when it is known a priori (the
  /// UAV paper's Remark 1: e.g. from the attitude of the camera that took the goal); else it is estimated
  /// from the goal image.
  std::optional<Eigen::Quaterniond> reference_rotation;
  /// The observation of `target_id`, or nullptr.
  const localization::TargetView* find(std::uint64_t target_id) const;
};

struct UavGoalResult {
  std::optional<UavGoal> goal;
  std::string error;  ///< why there is no goal
};

/// Detects the AprilTags of 8-bit images taken by `camera` from the same pose of the same still scene (real
/// goal images) and averages each target's corners over the images it was found in (the covariance is
/// the images' mean, not shrunk by their count: see below). The errors are carried through the reference
/// object's homography to every drone, so a goal's corner error is a bias of every drone's final pose:
/// several images of the goal shrink its random part, not the detector's own bias
/// (deploy/scenarios/README.md, the mothership).
UavGoalResult goalFromImages(const std::vector<cv::Mat>& images, const geometry::CameraModel& camera,
                             const std::string& source);

/// Renders I_R from the scenario `images` times (the scenario's image noise, a new draw each time): camera
/// `camera_name` (the mothership's) at reference_camera_pose, fixed targets where they are, each mounted
/// target where its vehicle's desired_pose puts it; then as goalFromImages. Fails without
/// reference_camera_pose or when the camera is not found.
UavGoalResult goalFromScenario(const scenario::Scenario& scenario, const std::string& camera_name, int images = 30);

/// What the mothership's site needs to know of a goal: its camera and the targets in it.
localization::GoalContents contentsOf(const UavGoal& goal);

std::string goalToJson(const UavGoal& goal);
UavGoalResult goalFromJson(const std::string& text, const std::string& source_name);
UavGoalResult loadGoalFile(const std::string& path);
/// Empty on success, else what failed.
std::string saveGoalFile(const UavGoal& goal, const std::string& path);

}  // namespace daisy::services::homography
