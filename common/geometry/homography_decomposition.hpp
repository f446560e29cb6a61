#pragma once
/// Euclidean homography and its decomposition into {R, t/d, n} (Faugeras' SVD construction as given
/// by Ma, Soatto, Kosecka and Sastry, "An Invitation to 3-D Vision", sec. 5.3), depth ratios and the
/// choice of one solution by positive depth and a prior on the plane normal.
///
/// Convention (both papers): points of the plane in the reference camera a map to camera b by
/// m̄_b = R m̄_a + x, with n the unit plane normal in a and d = nᵀ m̄_a > 0 the plane's distance, so
/// H_b_a = R + (x/d) nᵀ and, in normalized coordinates, m_b = α H_b_a m_a with depth ratio α = z_a / z_b
/// (greenhouse paper eqs. (24)-(27), UAV paper eqs. (22)-(24)).

#include <Eigen/Core>
#include <vector>

#include "geometry/homography.hpp"

namespace daisy::geometry {

/// H = A_b⁻¹ G_b_a A_a, scaled so that its middle singular value is 1 (greenhouse paper eq. (27),
/// UAV paper eq. (32)). The sign is left as G has it; `decomposeHomography` fixes it from the points.
Eigen::Matrix3d euclideanHomography(const Eigen::Matrix3d& G_b_a, const Eigen::Matrix3d& A_a,
                                    const Eigen::Matrix3d& A_b);

/// One solution of H = R + t nᵀ; t is the translation divided by the plane distance d.
struct HomographySolution {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  /// Every reference point in front of camera a and every current point in front of camera b.
  bool positive_depth = false;
  /// Angle between the normal and the prior, in the prior's camera (rad).
  double normal_error_rad = 0;
};

enum class DecompositionStatus {
  kOk,
  kInvalidHomography,  ///< H is not finite or singular
  kPureRotation,       ///< t = 0: R is known, n and the translation direction are not observable
  kNoPositiveDepth,    ///< no solution puts every point in front of both cameras
  kAmbiguous,          ///< the runner-up's normal is within `min_margin_rad` of the chosen one's
};

const char* toString(DecompositionStatus status);

struct DecompositionOptions {
  /// Normal prior (unit); e.g. the optical axis when the camera faces the plane.
  Eigen::Vector3d normal_prior = Eigen::Vector3d::UnitZ();
  /// Whether `normal_prior` is in camera b (compared with R n) rather than in camera a (compared with n).
  bool prior_in_b = false;
  /// Below this margin between the chosen normal's and the runner-up's angle to the prior: kAmbiguous.
  double min_margin_rad = 0.0;
  /// Relative gap of singular values below which H counts as a pure rotation.
  double pure_rotation_tolerance = 1e-10;
};

struct HomographyDecomposition {
  DecompositionStatus status = DecompositionStatus::kInvalidHomography;
  /// H with its scale (middle singular value 1) and sign (points in front) fixed.
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  /// Every solution (4 in general, 1 for a pure rotation), in construction order.
  std::vector<HomographySolution> solutions;
  /// Index of the chosen solution in `solutions`, or -1.
  int chosen = -1;
  /// Runner-up's normal error minus the chosen one's (rad); +inf when there is no runner-up.
  double margin_rad = 0;
  /// α_i = z_a,i / z_b,i for each reference point (greenhouse eq. (25), UAV eq. (22)).
  std::vector<double> depth_ratios;

  bool ok() const { return status == DecompositionStatus::kOk; }
  const HomographySolution& best() const { return solutions.at(static_cast<size_t>(chosen)); }
};

/// Decomposes H_b_a (any scale and sign) given the normalized coordinates m_a (reference camera)
/// and m_b (current camera) of the plane's points, and chooses the solution with positive depth
/// whose normal is closest to the prior.
HomographyDecomposition decomposeHomography(const Eigen::Matrix3d& H_b_a, const Points2& m_a,
                                            const Points2& m_b, const DecompositionOptions& options = {});

/// The solution of H_b_a = R + t nᵀ for a known unit normal n (in a): R maps every direction in the plane
/// as H does, R n = (H u) x (H v) for an orthonormal pair u, v ⊥ n; with noise, the nearest rotation.
/// H's scale and sign are fixed from m_a as in `decomposeHomography`. Used where the plane's normal is
/// known better than a four-point decomposition gives it: parallel planes, or a translation along the
/// normal, where the two physical solutions merge and a free decomposition is ill-conditioned.
HomographySolution decomposeHomographyWithNormal(const Eigen::Matrix3d& H_b_a, const Eigen::Vector3d& n,
                                                 const Points2& m_a);

/// Every solution {R, t, n} of a Euclidean homography already scaled to middle singular value 1.
std::vector<HomographySolution> homographySolutions(const Eigen::Matrix3d& H, double pure_rotation_tolerance);

/// α_i = 1 / (H m_a,i)_z: the depth ratio z_a / z_b of each point (H scaled as in `decomposeHomography`).
std::vector<double> depthRatios(const Eigen::Matrix3d& H, const Points2& m_a);

}  // namespace daisy::geometry
