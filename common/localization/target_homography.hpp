#pragma once
/// What the homography service computes per target and frame (greenhouse paper, seeds/000 section 3,
/// cases II and III, eqs. (20)-(29) and (30)-(38)), for a target T with corners s_i seen by camera C:
/// - G_plane: target plane (x, y of s_i, m) -> current pixels, whenever the corners allow it;
/// - when T is calibrated, against its reference view (reference_view.hpp): G = G_cur_ref from p*_i and
///   the current pixels p_i (eq. (27)), H = A⁻¹ G A and every decomposition candidate {R, x_h, n}
///   (eq. (25)) through geometry::greenhouse::cameraMotionFromReference, each candidate's reprojection
///   error of m̄*_i through T_Ccur_Cref = [R, d* x_h] (eq. (26));
/// - the chosen candidate: the normal prior n = (0, 0, 1) in Cref (nᵀ m̄* = d*) and, for a ground vehicle,
///   the planar constraint (the vehicle's z axis is G's and its origin on the floor) as well.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "localization/camera_intake.hpp"
#include "localization/reference_view.hpp"
#include "localization/target_view.hpp"

namespace daisy::localization {

/// Reprojection error given to a candidate that puts a corner behind the current camera (px).
inline constexpr double kBehindCameraErrorPx = 1e6;

/// One solution of H = R + x_h nᵀ (x_h = t / d*).
struct DecompositionCandidate {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d x_h = Eigen::Vector3d::Zero();
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  double reprojection_error_px = 0;
  /// Every point in front of both cameras.
  bool visible = false;
};

/// How the choice of a candidate ended.
enum class HomographyChoice {
  kChosen,                ///< a candidate was chosen
  kNotCalibrated,         ///< the target has no pose yet: G_plane only
  kDegenerateCorners,     ///< the corners give no plane homography
  kDegenerateReference,   ///< no homography from the reference view
  kInvalidDecomposition,  ///< H is not finite or singular
  kNoPositiveDepth,       ///< no candidate puts every point in front of both cameras
  kPureRotationBehind,    ///< a pure rotation with the corners behind the camera
};
/// "chosen", "not_calibrated", "degenerate_corners", ...: the counter suffix ("estimates.<...>").
const char* toString(HomographyChoice choice);

struct TargetHomography {
  std::uint64_t target_id = 0;
  HomographyChoice choice = HomographyChoice::kDegenerateCorners;
  /// For people (daisy/homography's choice_reason): why this candidate, or why none.
  std::string detail;
  std::optional<Eigen::Matrix3d> G_plane;          ///< target plane (m) -> current pixels
  std::optional<Eigen::Matrix3d> G;                ///< reference -> current pixels
  std::optional<Eigen::Matrix3d> H;                ///< Euclidean, scaled to middle singular value 1
  double alpha = 0;                                ///< depth ratio z*/z of the target's centre, eq. (25)
  double reference_distance_m = 0;                 ///< d*
  std::vector<DecompositionCandidate> candidates;  ///< at most 8
  int chosen_index = -1;
  /// How much better the chosen candidate is than the runner-up (rad; π when there is no runner-up).
  double margin = 0;

  /// T_Ccur_Cref = [R, d* x_h] of candidate `index` (eq. (26)).
  Pose cameraMotion(std::size_t index) const;
};

/// A target's homographies in one frame of one camera (one daisy/homography sample).
struct StampedHomography {
  std::uint64_t camera_id = 0;
  std::uint64_t vehicle_id = 0;
  std::uint64_t reference_camera_id = 0;  ///< the camera whose K made the reference view (0: none)
  std::int64_t stamp_ns = 0;
  std::uint64_t sequence_number = 0;
  TargetHomography homography;
};

/// The homographies of target `target_id` (corners `corners_T`, pose `T_G_T` when calibrated) in `view`
/// of `camera`, against its canonical reference view at distance `reference_distance_m` (> 0).
TargetHomography estimateTargetHomography(const TargetView& view, const RigCamera& camera,
                                          const std::array<Eigen::Vector3d, 4>& corners_T,
                                          const std::optional<Pose>& T_G_T, double reference_distance_m,
                                          bool ground_vehicle);

/// The same against any reference view (the paper's experiment photographed its own).
TargetHomography estimateTargetHomography(const TargetView& view, const RigCamera& camera,
                                          const std::array<Eigen::Vector3d, 4>& corners_T,
                                          const std::optional<Pose>& T_G_T, const ReferenceView& reference,
                                          bool ground_vehicle);

}  // namespace daisy::localization
