#pragma once
/// Pose of a planar target from one image of its corners: the plane-to-image homography, its closed
/// form [r1 r2 t] ~ A⁻¹ G (Zhang 2000), then 6-DOF least squares on reprojection error.

#include <Eigen/Core>
#include <limits>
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

/// Both planar-pose solutions of one target's corners, and whether the corners tell them apart.
struct PlanePoseSolutions {
  PlanePoseResult best;
  /// The other solution (runnerUpPlanePose); none when the target is seen so that only one fits.
  std::optional<PlanePoseResult> runner_up;
  /// runner_up's reprojection RMS over best's (>= 1); infinite without a runner-up.
  double error_ratio = std::numeric_limits<double>::infinity();
  /// How much worse the runner-up fits, as a chi-square with the corners' sigma: sum over the corners of
  /// (r_runner² - r_best²) / sigma². Infinite without a runner-up.
  double chi2_gap = std::numeric_limits<double>::infinity();
  /// True when the runner-up cannot be rejected (ambiguousPlanePose): best is then no more likely than it.
  bool ambiguous = false;
  /// The factor the covariances were scaled by (>= 1).
  double fit_scale = 1.0;
  bool ok() const { return best.ok(); }
};

/// The rule that calls a planar pose ambiguous: the runner-up fits the corners within `max_chi2_gap`
/// of the best (the corners' noise could make either the better), or its RMS is within
/// `min_error_ratio` of the best's (the corners' sigma may be too small, a real detector's often is).
struct PlanePoseAmbiguityRule {
  double max_chi2_gap = 9.0;
  double min_error_ratio = 2.0;
};

bool ambiguousPlanePose(double chi2_gap, double error_ratio, const PlanePoseAmbiguityRule& rule = {});

/// estimatePlanePose, then runnerUpPlanePose, then the rule. Both covariances are scaled by the best
/// fit's chi-square per degree of freedom when it is above 1: corners that fit worse than `sigma_px` says
/// (a detector's optimistic sigma, intrinsics that do not quite match the lens, a bent target) make the
/// pose that much less certain.
PlanePoseSolutions solvePlanePose(const Points2& corners_T, const Points2& pixels_px, const Eigen::Matrix3d& K,
                                  double sigma_px, const PlanePoseAmbiguityRule& rule = {});

}  // namespace daisy::geometry
