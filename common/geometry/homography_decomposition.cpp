#include "geometry/homography_decomposition.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/rotation.hpp"

namespace daisy::geometry {
namespace {

double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

Eigen::Matrix3d scaleToUnitMiddleSingularValue(const Eigen::Matrix3d& H) {
  // σ2² is the middle eigenvalue of HᵀH; the closed-form 3x3 eigenvalues are several times faster than a
  // Jacobi SVD and as accurate for homographies (tests/unit/geometry keep 1e-9).
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen;
  eigen.computeDirect(H.transpose() * H, Eigen::EigenvaluesOnly);
  const double middle = std::sqrt(std::max(0.0, eigen.eigenvalues()(1)));
  return middle > 0 ? Eigen::Matrix3d(H / middle) : Eigen::Matrix3d(H);
}

}  // namespace

const char* toString(DecompositionStatus status) {
  switch (status) {
    case DecompositionStatus::kOk: return "ok";
    case DecompositionStatus::kInvalidHomography: return "the homography is not finite or is singular";
    case DecompositionStatus::kPureRotation: return "no translation: the plane normal is not observable";
    case DecompositionStatus::kNoPositiveDepth: return "no solution has every point in front of both cameras";
    case DecompositionStatus::kAmbiguous: return "two solutions fit the normal prior about equally well";
  }
  return "unknown";
}

Eigen::Matrix3d euclideanHomography(const Eigen::Matrix3d& G_b_a, const Eigen::Matrix3d& A_a,
                                    const Eigen::Matrix3d& A_b) {
  return scaleToUnitMiddleSingularValue(A_b.inverse() * G_b_a * A_a);
}

namespace {

/// The solutions from H (middle singular value 1), its singular values and right singular vectors.
std::vector<HomographySolution> solutionsFromSvd(const Eigen::Matrix3d& H, const Eigen::Vector3d& sigma,
                                                 Eigen::Matrix3d V, double pure_rotation_tolerance) {
  // HᵀH = V diag(σ1², 1, σ3²) Vᵀ; the plane's normal lies in span(v1, v3).
  const double s1 = sigma(0) * sigma(0), s3 = sigma(2) * sigma(2);
  std::vector<HomographySolution> solutions;
  if (s1 - s3 <= pure_rotation_tolerance * s1) {
    HomographySolution rotation;
    const Eigen::JacobiSVD<Eigen::Matrix3d> full(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    rotation.R = full.matrixU() * full.matrixV().transpose();
    if (rotation.R.determinant() < 0) rotation.R = -rotation.R;
    solutions.push_back(rotation);
    return solutions;
  }
  if (V.determinant() < 0) V = -V;
  const Eigen::Vector3d v1 = V.col(0), v2 = V.col(1), v3 = V.col(2);
  const double a = std::sqrt(std::max(0.0, 1 - s3)), b = std::sqrt(std::max(0.0, s1 - 1));
  const double scale = std::sqrt(s1 - s3);
  const Eigen::Vector3d u1 = (a * v1 + b * v3) / scale;
  const Eigen::Vector3d u2 = (a * v1 - b * v3) / scale;
  const Eigen::Vector3d Hv2 = H * v2;
  for (const Eigen::Vector3d& u : {u1, u2}) {
    Eigen::Matrix3d U, W;
    U << v2, u, v2.cross(u);
    const Eigen::Vector3d Hu = H * u;
    W << Hv2, Hu, Hv2.cross(Hu);
    HomographySolution solution;
    solution.R = W * U.transpose();
    solution.n = v2.cross(u).normalized();
    solution.t = (H - solution.R) * solution.n;
    solutions.push_back(solution);
  }
  for (int k = 0; k < 2; ++k) {
    HomographySolution mirrored = solutions[static_cast<size_t>(k)];
    mirrored.n = -mirrored.n;
    mirrored.t = -mirrored.t;
    solutions.push_back(mirrored);
  }
  return solutions;
}

}  // namespace

HomographySolution decomposeHomographyWithNormal(const Eigen::Matrix3d& H_b_a, const Eigen::Vector3d& n,
                                                 const Points2& m_a) {
  Eigen::Matrix3d H = scaleToUnitMiddleSingularValue(H_b_a);
  if (!m_a.empty() && H.row(2).dot(m_a.front().homogeneous()) < 0) H = -H;
  HomographySolution solution;
  solution.n = n.normalized();
  const Eigen::Vector3d u = solution.n.unitOrthogonal(), v = solution.n.cross(u);
  const Eigen::Vector3d Hu = H * u, Hv = H * v;
  Eigen::Matrix3d in_b, in_a;
  in_b << Hu, Hv, Hu.cross(Hv);
  in_a << u, v, solution.n;
  solution.R = nearestRotation(in_b * in_a.transpose());
  solution.t = (H - solution.R) * solution.n;
  solution.positive_depth = true;
  return solution;
}

std::vector<HomographySolution> homographySolutions(const Eigen::Matrix3d& H, double pure_rotation_tolerance) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullV);
  return solutionsFromSvd(H, svd.singularValues(), svd.matrixV(), pure_rotation_tolerance);
}

std::vector<double> depthRatios(const Eigen::Matrix3d& H, const Points2& m_a) {
  std::vector<double> ratios;
  ratios.reserve(m_a.size());
  for (const auto& m : m_a) ratios.push_back(1.0 / H.row(2).dot(m.homogeneous()));
  return ratios;
}

HomographyDecomposition decomposeHomography(const Eigen::Matrix3d& H_b_a, const Points2& m_a,
                                            const Points2& m_b, const DecompositionOptions& options) {
  HomographyDecomposition result;
  if (!H_b_a.allFinite() || m_a.empty() || m_a.size() != m_b.size()) return result;
  // One SVD serves the scale and the solutions: scaling H by 1/σ2 scales σ and keeps V.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H_b_a, Eigen::ComputeFullV);
  const double middle = svd.singularValues()(1);
  if (!(middle > 0)) return result;
  Eigen::Matrix3d H = H_b_a / middle;
  if (!H.allFinite() || std::abs(H.determinant()) < 1e-12) return result;
  // Sign: m_b = α H m_a with α > 0 for a point in front of both cameras.
  if (H.row(2).dot(m_a.front().homogeneous()) < 0) H = -H;
  result.H = H;
  result.depth_ratios = depthRatios(H, m_a);
  result.solutions = solutionsFromSvd(H, svd.singularValues() / middle, svd.matrixV(), options.pure_rotation_tolerance);
  if (result.solutions.size() == 1) {
    result.status = DecompositionStatus::kPureRotation;
    result.chosen = 0;
    result.margin_rad = std::numeric_limits<double>::infinity();
    return result;
  }
  const Eigen::Vector3d prior = options.normal_prior.normalized();
  double best = std::numeric_limits<double>::infinity(), runner_up = best;
  for (size_t k = 0; k < result.solutions.size(); ++k) {
    HomographySolution& s = result.solutions[k];
    // Reference points in front of a: nᵀ m_a = d / z_a > 0. Current points in front of b:
    // (R n)ᵀ m_b has the sign of d_b / d = 1 + nᵀ Rᵀ t (the plane's distance from camera b).
    const Eigen::Vector3d n_b = s.R * s.n;
    const double distance_ratio = 1 + n_b.dot(s.t);
    bool in_front = distance_ratio > 0;
    for (size_t i = 0; i < m_a.size() && in_front; ++i)
      in_front = s.n.dot(m_a[i].homogeneous()) > 0 && n_b.dot(m_b[i].homogeneous()) > 0;
    s.positive_depth = in_front;
    s.normal_error_rad = angleBetween(options.prior_in_b ? n_b : s.n, prior);
    if (!in_front) continue;
    if (s.normal_error_rad < best) {
      runner_up = best;
      best = s.normal_error_rad;
      result.chosen = static_cast<int>(k);
    } else if (s.normal_error_rad < runner_up) {
      runner_up = s.normal_error_rad;
    }
  }
  if (result.chosen < 0) {
    result.status = DecompositionStatus::kNoPositiveDepth;
    return result;
  }
  result.margin_rad = runner_up - best;
  result.status =
      result.margin_rad < options.min_margin_rad ? DecompositionStatus::kAmbiguous : DecompositionStatus::kOk;
  return result;
}

}  // namespace daisy::geometry
