#pragma once
/// The inputs and the output of daisy's vehicle estimators (seed_estimator.hpp, rig_estimator.hpp): the
/// localizing targets seen at one instant, and one estimate of T_G_V.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "localization/camera_intake.hpp"
#include "localization/pose_jacobians.hpp"
#include "localization/reference_view.hpp"
#include "localization/target_homography.hpp"
#include "localization/target_view.hpp"
#include "mapping/target_map.hpp"

namespace daisy::localization {

/// One site target seen by one camera of the rig at the instant being estimated.
struct Sighting {
  const RigCamera* camera = nullptr;
  TargetView view;
  std::array<Eigen::Vector3d, 4> corners_T{};  ///< s_i
  /// T_G_T, its covariance and chain depth when the target localizes (surveyed or calibrated). The
  /// estimators take only sightings that have it.
  std::optional<mapping::Localizer> localizer;
  /// The homography service's estimate for this view, when it arrived (the seed method needs it).
  const TargetHomography* homography = nullptr;
  /// The target's reference view when it is not the canonical one at the homography's d* (the paper's
  /// experiment photographed its own, reference_view.hpp).
  const ReferenceView* reference = nullptr;
};

/// A target, camera and greenhouse-paper case (2 forward, 3 reverse; 0 for the rig estimator) that an
/// estimate rests on.
struct PoseSource {
  std::uint64_t target_id = 0;
  std::uint64_t camera_id = 0;
  int paper_case = 0;
};

/// One estimate of T_G_V.
struct VehicleEstimate {
  Pose T_G_V = Pose::Identity();
  Matrix6 covariance = Matrix6::Zero();  ///< over (δt, δθ) in G
  std::vector<PoseSource> sources;
  /// Largest chain depth of the targets it rests on.
  int depth = 0;
  double rms_px = 0;
  /// 0: measured at its stamp. Else the track's coast (pose_track.hpp), this long after the last
  /// measured pose; it rests on no target.
  std::int64_t coasted_ns = 0;
};

}  // namespace daisy::localization
