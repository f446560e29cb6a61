#include "geometry/homography.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace daisy::geometry {
namespace {

/// Hartley normalization: centroid to the origin, mean distance sqrt(2).
Eigen::Matrix3d normalizingTransform(const Points2& points) {
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const auto& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  double mean_distance = 0;
  for (const auto& p : points) mean_distance += (p - centroid).norm();
  mean_distance /= static_cast<double>(points.size());
  const double s = mean_distance > 0 ? std::sqrt(2.0) / mean_distance : 1.0;
  Eigen::Matrix3d T;
  T << s, 0, -s * centroid.x(), 0, s, -s * centroid.y(), 0, 0, 1;
  return T;
}

bool allFinite(const Points2& points) {
  for (const auto& p : points)
    if (!p.allFinite()) return false;
  return true;
}

/// Twice the signed area of the triangle, relative to the squared longest side.
double relativeArea(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const Eigen::Vector2d ab = b - a, ac = c - a, bc = c - b;
  const double longest = std::max({ab.squaredNorm(), ac.squaredNorm(), bc.squaredNorm()});
  if (longest == 0) return 0;
  return std::abs(ab.x() * ac.y() - ab.y() * ac.x()) / longest;
}

HomographyStatus checkConfiguration(const Points2& points, double tolerance) {
  const size_t n = points.size();
  double scale = 0;
  for (const auto& p : points) scale = std::max(scale, p.cwiseAbs().maxCoeff());
  const double duplicate_distance = tolerance * std::max(scale, 1.0);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j)
      if ((points[i] - points[j]).norm() <= duplicate_distance) return HomographyStatus::kDuplicatePoints;
  if (n == 4) {
    for (size_t i = 0; i < 4; ++i) {
      const size_t j = (i + 1) % 4, k = (i + 2) % 4;
      if (relativeArea(points[i], points[j], points[k]) <= 1e3 * tolerance)
        return HomographyStatus::kCollinearPoints;
    }
    return HomographyStatus::kOk;
  }
  // More than four points: degenerate when all lie on one line (second principal axis vanishes).
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const auto& p : points) centroid += p;
  centroid /= static_cast<double>(n);
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const auto& p : points) scatter += (p - centroid) * (p - centroid).transpose();
  const Eigen::Vector2d eigenvalues = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(scatter).eigenvalues();
  if (eigenvalues(0) <= 1e3 * tolerance * eigenvalues(1)) return HomographyStatus::kCollinearPoints;
  return HomographyStatus::kOk;
}

/// The projective map taking e1, e2, e3 and (1, 1, 1) to the four points (Hartley & Zisserman, 2nd ed.,
/// exercise 2.10 (iii)). False when three of them are collinear.
bool basisMap(const Points2& p, Eigen::Matrix3d& P) {
  Eigen::Matrix3d M;
  M << p[0].homogeneous(), p[1].homogeneous(), p[2].homogeneous();
  Eigen::Matrix3d M_inverse;
  bool invertible = false;
  M.computeInverseWithCheck(M_inverse, invertible, 1e-12);
  if (!invertible) return false;
  const Eigen::Vector3d lambda = M_inverse * p[3].homogeneous();
  if (!(lambda.cwiseAbs().minCoeff() > 1e-12 * lambda.cwiseAbs().maxCoeff())) return false;
  P = M * lambda.asDiagonal();
  return true;
}

/// DLT in normalized coordinates. Four points: exact, composed from the two basis maps (a closed form
/// that costs a fifth of the 8x8 solve); more: least squares.
bool solveDlt(const Points2& a, const Points2& b, Eigen::Matrix3d& G_normalized) {
  const size_t n = a.size();
  if (n == 4) {
    Eigen::Matrix3d P_a, P_b;
    if (basisMap(a, P_a) && basisMap(b, P_b)) {
      G_normalized = P_b * P_a.inverse();
      if (G_normalized.allFinite()) return true;
    }
  }
  Eigen::Matrix<double, 9, 9> AtA = Eigen::Matrix<double, 9, 9>::Zero();
  for (size_t i = 0; i < n; ++i) {
    const double x = a[i].x(), y = a[i].y(), u = b[i].x(), v = b[i].y();
    Eigen::Matrix<double, 9, 1> r1, r2;
    r1 << x, y, 1, 0, 0, 0, -u * x, -u * y, -u;
    r2 << 0, 0, 0, x, y, 1, -v * x, -v * y, -v;
    AtA.noalias() += r1 * r1.transpose() + r2 * r2.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> solver(AtA);
  const Eigen::Matrix<double, 9, 1> h = solver.eigenvectors().col(0);
  // A second (near-)zero eigenvalue means the correspondences do not fix G.
  if (solver.eigenvalues()(1) <= 1e-12 * solver.eigenvalues()(8)) return false;
  G_normalized << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  return G_normalized.allFinite();
}

double transferRms(const Eigen::Matrix3d& G, const Points2& a, const Points2& b) {
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) sum += (applyHomography(G, a[i]) - b[i]).squaredNorm();
  return std::sqrt(sum / static_cast<double>(a.size()));
}

/// Levenberg-Marquardt on sum |b_i - G(a_i)|^2 over the 9 entries of G (the scale gauge is damped away).
Eigen::Matrix3d refineGeometric(const Eigen::Matrix3d& G0, const Points2& a, const Points2& b,
                                int max_iterations) {
  Eigen::Matrix3d G = G0 / G0.norm();
  double cost = 0;
  for (size_t i = 0; i < a.size(); ++i) cost += (applyHomography(G, a[i]) - b[i]).squaredNorm();
  double lambda = 1e-3;
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    Eigen::Matrix<double, 9, 9> JtJ = Eigen::Matrix<double, 9, 9>::Zero();
    Eigen::Matrix<double, 9, 1> Jtr = Eigen::Matrix<double, 9, 1>::Zero();
    for (size_t i = 0; i < a.size(); ++i) {
      const Eigen::Vector3d x = a[i].homogeneous();
      const Eigen::Vector3d q = G * x;
      const double w = q.z();
      const double u = q.x() / w, v = q.y() / w;
      Eigen::Matrix<double, 2, 9> J = Eigen::Matrix<double, 2, 9>::Zero();
      J.block<1, 3>(0, 0) = x.transpose() / w;
      J.block<1, 3>(0, 6) = -u * x.transpose() / w;
      J.block<1, 3>(1, 3) = x.transpose() / w;
      J.block<1, 3>(1, 6) = -v * x.transpose() / w;
      const Eigen::Vector2d r(u - b[i].x(), v - b[i].y());
      JtJ.noalias() += J.transpose() * J;
      Jtr.noalias() += J.transpose() * r;
    }
    bool improved = false;
    for (int attempt = 0; attempt < 8 && !improved; ++attempt) {
      Eigen::Matrix<double, 9, 9> A = JtJ;
      A.diagonal() *= (1 + lambda);
      A.diagonal().array() += 1e-12;
      const Eigen::Matrix<double, 9, 1> step = A.ldlt().solve(-Jtr);
      Eigen::Matrix3d candidate = G;
      for (int k = 0; k < 9; ++k) candidate(k / 3, k % 3) += step(k);
      candidate /= candidate.norm();
      double candidate_cost = 0;
      for (size_t i = 0; i < a.size(); ++i)
        candidate_cost += (applyHomography(candidate, a[i]) - b[i]).squaredNorm();
      if (std::isfinite(candidate_cost) && candidate_cost < cost) {
        const double relative_decrease = (cost - candidate_cost) / std::max(cost, 1e-300);
        G = candidate;
        cost = candidate_cost;
        lambda = std::max(lambda / 10, 1e-12);
        improved = true;
        if (relative_decrease < 1e-12) return G;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  return G;
}

}  // namespace

const char* toString(HomographyStatus status) {
  switch (status) {
    case HomographyStatus::kOk: return "ok";
    case HomographyStatus::kTooFewPoints: return "fewer than 4 point correspondences";
    case HomographyStatus::kSizeMismatch: return "the two point lists differ in length";
    case HomographyStatus::kNonFinite: return "a coordinate is NaN or infinite";
    case HomographyStatus::kPointAtInfinity: return "a point is at, or maps to, infinity";
    case HomographyStatus::kDuplicatePoints: return "two points coincide";
    case HomographyStatus::kCollinearPoints: return "three or more points are collinear";
    case HomographyStatus::kSingular: return "the homography is singular";
  }
  return "unknown";
}

Points2 normalizedPoints(const Points2& pixels_px, const Eigen::Matrix3d& A) {
  const Eigen::Matrix3d A_inverse = A.inverse();
  Points2 m;
  m.reserve(pixels_px.size());
  for (const auto& p : pixels_px) m.push_back((A_inverse * p.homogeneous()).hnormalized());
  return m;
}

HomographyResult estimateHomography(const Points2& points_a, const Points2& points_b,
                                    const HomographyOptions& options) {
  HomographyResult result;
  if (points_a.size() != points_b.size()) {
    result.status = HomographyStatus::kSizeMismatch;
    return result;
  }
  if (points_a.size() < 4) {
    result.status = HomographyStatus::kTooFewPoints;
    return result;
  }
  if (!allFinite(points_a) || !allFinite(points_b)) {
    result.status = HomographyStatus::kNonFinite;
    return result;
  }
  for (const Points2* points : {&points_a, &points_b}) {
    const HomographyStatus configuration = checkConfiguration(*points, options.degeneracy_tolerance);
    if (configuration != HomographyStatus::kOk) {
      result.status = configuration;
      return result;
    }
  }

  const Eigen::Matrix3d Ta = normalizingTransform(points_a);
  const Eigen::Matrix3d Tb = normalizingTransform(points_b);
  Points2 a(points_a.size()), b(points_b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    a[i] = (Ta * points_a[i].homogeneous()).head<2>();
    b[i] = (Tb * points_b[i].homogeneous()).head<2>();
  }
  Eigen::Matrix3d G_normalized;
  if (!solveDlt(a, b, G_normalized)) {
    result.status = HomographyStatus::kSingular;
    return result;
  }
  if (a.size() > 4 && options.max_refinement_iterations > 0)
    G_normalized = refineGeometric(G_normalized, a, b, options.max_refinement_iterations);

  Eigen::Matrix3d G = Tb.inverse() * G_normalized * Ta;
  G /= G.norm();
  if (!G.allFinite()) {
    result.status = HomographyStatus::kSingular;
    return result;
  }
  // |det| of a unit-norm 3x3 is at most 3^-1.5; far below that G squashes the plane to a line.
  const double det = G.determinant();
  if (std::abs(det) < 1e-14) {
    result.status = HomographyStatus::kSingular;
    return result;
  }
  // All points must map to the same side of the line at infinity (a physical view of a plane).
  double w_sign = 0;
  for (const auto& p : points_a) {
    const double w = G.row(2).dot(p.homogeneous());
    const double w_scale = G.row(2).cwiseAbs().dot(p.homogeneous().cwiseAbs());
    if (std::abs(w) <= 1e-12 * w_scale) {
      result.status = HomographyStatus::kPointAtInfinity;
      return result;
    }
    if (w_sign == 0) w_sign = w;
    if (w * w_sign < 0) {
      result.status = HomographyStatus::kPointAtInfinity;
      return result;
    }
  }
  if (w_sign < 0) G = -G;
  result.G = G;
  result.rms_error = transferRms(G, points_a, points_b);
  result.status = HomographyStatus::kOk;
  return result;
}

HomographyResult estimateHomography(const Points3& points_a, const Points3& points_b,
                                    const HomographyOptions& options) {
  HomographyResult result;
  if (points_a.size() != points_b.size()) {
    result.status = HomographyStatus::kSizeMismatch;
    return result;
  }
  Points2 a, b;
  a.reserve(points_a.size());
  b.reserve(points_b.size());
  for (size_t i = 0; i < points_a.size(); ++i) {
    if (!points_a[i].allFinite() || !points_b[i].allFinite()) {
      result.status = HomographyStatus::kNonFinite;
      return result;
    }
    const double wa = points_a[i].z(), wb = points_b[i].z();
    if (std::abs(wa) <= 1e-12 * points_a[i].norm() || std::abs(wb) <= 1e-12 * points_b[i].norm()) {
      result.status = HomographyStatus::kPointAtInfinity;
      return result;
    }
    a.push_back(points_a[i].head<2>() / wa);
    b.push_back(points_b[i].head<2>() / wb);
  }
  return estimateHomography(a, b, options);
}

}  // namespace daisy::geometry
