#pragma once
/// Pose of a planar target from one image of its corners: the plane-to-image homography, its closed
/// form [r1 r2 t] ~ A⁻¹ G (Zhang 2000), then 6-DOF least squares on reprojection error.

#include <Eigen/Core>
#include <optional>

#include "geometry/camera.hpp"
#include "geometry/homography.hpp"
#include "geometry/pose_estimation.hpp"

namespace daisy::geometry {

struct PlanePoseResult {
  PoseStatus status = PoseStatus::kTooFewPoints;
  /// Set when the homography failed (status is then kDegenerate or kNonFinite).
  HomographyStatus homography_status = HomographyStatus::kOk;
  /// Target in the camera: p_C = T_C_T * p_T.
  Pose T_C_T = Pose::Identity();
  /// Covariance of T_C_T over (δt, δθ) in C: t <- t + δt, R <- exp([δθ]x) R.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  double rms_px = 0;
  int iterations = 0;  ///< of the reprojection-error refinement
  bool ok() const { return status == PoseStatus::kOk; }
};

/// T_C_T from homography H_C_T mapping plane coordinates (x, y, 1) to normalized image coordinates.
/// The plane is in front of the camera (t_z > 0).
Pose poseFromPlaneHomography(const Eigen::Matrix3d& H_C_T);

/// T_C_T from >= 4 corners (x, y on the target plane z = 0, metres) and their undistorted pixels,
/// with isotropic corner noise `sigma_px` for the covariance.
PlanePoseResult estimatePlanePose(const Points2& corners_T, const Points2& pixels_px, const Eigen::Matrix3d& K,
                                  double sigma_px = 1.0);

/// The start of a planar target's other pose solution: T_C_T with the target's normal mirrored about the
/// line of sight to its centre (the two-fold ambiguity of a small or distant planar target: tilted
/// toward the camera or away from it by the same angle fits its corners nearly alike). The translation
/// is kept; refining from here finds the runner-up.
Pose mirroredPlanePose(const Pose& T_C_T);

/// The other planar-pose solution of the corners `best` was estimated from (refined from
/// mirroredPlanePose(best.T_C_T)); nullopt when the refinement fails or converges back to `best`. Its
/// rms_px against best's says how well the corners tell the two apart.
std::optional<PlanePoseResult> runnerUpPlanePose(const Points2& corners_T, const Points2& pixels_px,
                                                 const Eigen::Matrix3d& K, double sigma_px,
                                                 const PlanePoseResult& best);

}  // namespace daisy::geometry
