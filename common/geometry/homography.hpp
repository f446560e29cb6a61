#pragma once
/// Projective homography between two images of a plane: p_b ~ G_b_a p_a.
/// Normalized DLT (Hartley), then Levenberg-Marquardt on the transfer error in image b.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace daisy::geometry {

using Points2 = std::vector<Eigen::Vector2d>;
using Points3 = std::vector<Eigen::Vector3d>;

/// Why an estimate failed; kOk when it did not.
enum class HomographyStatus {
  kOk,
  kTooFewPoints,      ///< fewer than 4 correspondences
  kSizeMismatch,      ///< the two point lists differ in length
  kNonFinite,         ///< a coordinate is NaN or infinite
  kPointAtInfinity,   ///< a given point has w = 0, or a point maps to (or across) the line at infinity
  kDuplicatePoints,   ///< two points coincide in one of the images
  kCollinearPoints,   ///< three of four points (or all points) lie on one line
  kSingular,          ///< the estimated G is (numerically) singular
};

/// Human-readable reason for a status, for logs and error messages.
const char* toString(HomographyStatus status);

struct HomographyOptions {
  /// Relative tolerance below which a triangle counts as collinear / two points as duplicates.
  double degeneracy_tolerance = 1e-9;
  /// Maximum Levenberg-Marquardt iterations of the geometric refinement (n > 4 only; 4 points are exact).
  int max_refinement_iterations = 10;
};

struct HomographyResult {
  HomographyStatus status = HomographyStatus::kTooFewPoints;
  /// G_b_a, scaled to unit Frobenius norm with G(2,2) >= 0 where possible. Valid when ok().
  Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
  /// Root-mean-square transfer error in image b (same units as the inputs, e.g. px).
  double rms_error = 0;
  bool ok() const { return status == HomographyStatus::kOk; }
};

/// G_b_a from n >= 4 correspondences points_a[i] <-> points_b[i] (pixels or normalized coordinates).
HomographyResult estimateHomography(const Points2& points_a, const Points2& points_b,
                                    const HomographyOptions& options = {});

/// The same for homogeneous inputs (x, y, w); a point with w = 0 returns kPointAtInfinity.
HomographyResult estimateHomography(const Points3& points_a, const Points3& points_b,
                                    const HomographyOptions& options = {});

/// Normalized coordinates A⁻¹ p of pixels (ideal pinhole; undistort first when the camera has distortion).
Points2 normalizedPoints(const Points2& pixels_px, const Eigen::Matrix3d& A);

/// Applies a homography to a 2-D point (no check for w = 0).
inline Eigen::Vector2d applyHomography(const Eigen::Matrix3d& G, const Eigen::Vector2d& p) {
  const Eigen::Vector3d q = G * p.homogeneous();
  return q.head<2>() / q.z();
}

}  // namespace daisy::geometry
