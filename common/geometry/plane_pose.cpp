#include "geometry/plane_pose.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "geometry/rotation.hpp"

namespace daisy::geometry {

Pose poseFromPlaneHomography(const Eigen::Matrix3d& H_C_T) {
  Eigen::Matrix3d H = H_C_T;
  const double scale = 2.0 / (H.col(0).norm() + H.col(1).norm());
  H *= scale;
  if (H(2, 2) < 0) H = -H;  // the target's origin is in front: t_z > 0
  // Orthonormalize r1, r2 symmetrically about their bisector (the refinement that follows removes the
  // remaining difference to the nearest rotation; an SVD here costs more than the whole refinement).
  const Eigen::Vector3d a = H.col(0).normalized(), b = H.col(1).normalized();
  const Eigen::Vector3d c = (a + b).normalized(), d = (a - b).normalized();
  const Eigen::Vector3d r1 = (c + d) / std::sqrt(2.0), r2 = (c - d) / std::sqrt(2.0);
  Pose T_C_T = Pose::Identity();
  T_C_T.linear() << r1, r2, r1.cross(r2);
  T_C_T.translation() = H.col(2);
  return T_C_T;
}

Pose mirroredPlanePose(const Pose& T_C_T) {
  const Eigen::Vector3d v = T_C_T.translation().normalized();
  const Eigen::Vector3d n = T_C_T.linear().col(2);
  const Eigen::Vector3d mirrored = 2 * n.dot(v) * v - n;
  Pose out = T_C_T;
  out.linear() = Eigen::Quaterniond::FromTwoVectors(n, mirrored).toRotationMatrix() * T_C_T.linear();
  return out;
}

namespace {

/// The 6-DOF least-squares refinement of T_C_T from `start`.
PlanePoseResult refinePlanePose(const Points2& corners_T, const Points2& pixels_px, const Eigen::Matrix3d& K,
                                double sigma_px, const Pose& start) {
  // Refine as a target problem in the camera frame (the camera plays G, T_G_C = I): the target turns
  // about its own centre, near its corners, which keeps rotation and translation nearly decoupled
  // (perturbing the camera about its own centre couples them and converges slowly).
  std::vector<PoseObservation> observations(corners_T.size());
  const Eigen::Matrix2d covariance = sigma_px * sigma_px * Eigen::Matrix2d::Identity();
  for (size_t i = 0; i < corners_T.size(); ++i) {
    observations[i].K = K;
    observations[i].point = Eigen::Vector3d(corners_T[i].x(), corners_T[i].y(), 0.0);  // in the target
    observations[i].pixel_px = pixels_px[i];
    observations[i].covariance_px = covariance;
  }
  // Four corners fix the tilt weakly, so the iteration converges linearly (each step about a tenth of
  // the last). A step below 1e-4 (m, rad) is taken as the last: what remains is ~1e-5, a hundredth of
  // what corner noise of 0.5 px leaves (bench_geometry: 2.9 mm, 0.89 deg, unchanged by stopping here).
  PoseEstimationOptions options;
  options.step_tolerance = 1e-4;
  options.relative_cost_tolerance = 1e-6;
  const PoseEstimate refined = estimateTargetPose(observations, start, PoseModel::kFull6Dof, options);
  PlanePoseResult result;
  result.status = refined.status;
  result.T_C_T = refined.T_G_B;
  result.covariance = refined.covariance;
  result.rms_px = refined.rms_px;
  result.iterations = refined.iterations;
  return result;
}

}  // namespace

PlanePoseResult estimatePlanePose(const Points2& corners_T, const Points2& pixels_px,
                                  const Eigen::Matrix3d& K, double sigma_px) {
  PlanePoseResult result;
  if (!K.allFinite() || !(K(0, 0) > 0) || !(K(1, 1) > 0) || !std::isfinite(sigma_px) || !(sigma_px > 0)) {
    result.status = PoseStatus::kNonFinite;
    return result;
  }
  Points2 normalized;
  normalized.reserve(pixels_px.size());
  for (const auto& p : pixels_px) {
    const double y = (p.y() - K(1, 2)) / K(1, 1);
    normalized.emplace_back((p.x() - K(0, 2) - K(0, 1) * y) / K(0, 0), y);
  }
  const HomographyResult homography = estimateHomography(corners_T, normalized);
  if (!homography.ok()) {
    result.homography_status = homography.status;
    result.status = homography.status == HomographyStatus::kNonFinite ? PoseStatus::kNonFinite
                    : homography.status == HomographyStatus::kTooFewPoints ||
                            homography.status == HomographyStatus::kSizeMismatch
                        ? PoseStatus::kTooFewPoints
                        : PoseStatus::kDegenerate;
    return result;
  }
  return refinePlanePose(corners_T, pixels_px, K, sigma_px, poseFromPlaneHomography(homography.G));
}

std::optional<PlanePoseResult> runnerUpPlanePose(const Points2& corners_T, const Points2& pixels_px,
                                                 const Eigen::Matrix3d& K, double sigma_px,
                                                 const PlanePoseResult& best) {
  if (!best.ok()) return std::nullopt;
  PlanePoseResult other = refinePlanePose(corners_T, pixels_px, K, sigma_px, mirroredPlanePose(best.T_C_T));
  // Converged back to `best` (a target seen face-on has a single solution).
  if (!other.ok() || rotationAngle(other.T_C_T.linear() * best.T_C_T.linear().transpose()) < 1e-3)
    return std::nullopt;
  return other;
}

bool ambiguousPlanePose(double chi2_gap, double error_ratio, const PlanePoseAmbiguityRule& rule) {
  return chi2_gap < rule.max_chi2_gap || error_ratio < rule.min_error_ratio;
}

PlanePoseSolutions solvePlanePose(const Points2& corners_T, const Points2& pixels_px, const Eigen::Matrix3d& K,
                                  double sigma_px, const PlanePoseAmbiguityRule& rule) {
  PlanePoseSolutions out;
  out.best = estimatePlanePose(corners_T, pixels_px, K, sigma_px);
  if (!out.best.ok()) return out;
  out.runner_up = runnerUpPlanePose(corners_T, pixels_px, K, sigma_px, out.best);
  // The refinement may land on the worse of the two first: best is the one that fits better.
  if (out.runner_up && out.runner_up->rms_px < out.best.rms_px) std::swap(out.best, *out.runner_up);
  const double n = static_cast<double>(pixels_px.size());
  const double best_ss = n * out.best.rms_px * out.best.rms_px;
  if (2 * n > 6) out.fit_scale = std::max(1.0, best_ss / (sigma_px * sigma_px) / (2 * n - 6));
  out.best.covariance *= out.fit_scale;
  if (!out.runner_up) return out;
  out.runner_up->covariance *= out.fit_scale;
  const double other_ss = n * out.runner_up->rms_px * out.runner_up->rms_px;
  out.chi2_gap = (other_ss - best_ss) / (sigma_px * sigma_px);
  out.error_ratio = out.best.rms_px > 0 ? out.runner_up->rms_px / out.best.rms_px
                                        : std::numeric_limits<double>::infinity();
  out.ambiguous = ambiguousPlanePose(out.chi2_gap, out.error_ratio, rule);
  return out;
}

}  // namespace daisy::geometry
