#include "geometry/uav_regulation.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "geometry/rotation.hpp"

namespace daisy::geometry::uav {
Eigen::Vector3d rotationError(const Eigen::Matrix3d& R_prime, const Eigen::Matrix3d& R_rd) {
  return unitQuaternion(R_prime).vec() - unitQuaternion(R_rd).vec();  // eq. (38)
}

Eigen::Matrix3d nearestRotationAbout(const Eigen::Matrix3d& R, const Eigen::Vector3d& n) {
  const Eigen::Vector3d w(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  const double angle = std::atan2(n.dot(w), R.trace() - n.dot(R * n));
  return Eigen::AngleAxisd(angle, n.normalized()).toRotationMatrix();
}

UavHomographies uavHomographies(const UavImagePoints& points, const Eigen::Matrix3d& A, const Eigen::Matrix3d& R_star_r) {
  return updateUavHomographies(UavHomographies{}, points, A, R_star_r,
                               kUavPoints | kReferencePoints | kDesiredPoints | kReferenceAprioriPoints);
}

UavHomographies updateUavHomographies(const UavHomographies& base, const UavImagePoints& points, const Eigen::Matrix3d& A,
                                      const Eigen::Matrix3d& R_star_r, unsigned changed) {
  UavHomographies h = base;
  if (!base.ok()) changed = kUavPoints | kReferencePoints | kDesiredPoints | kReferenceAprioriPoints;
  const bool new_G = changed & (kUavPoints | kReferencePoints);
  const bool new_G_rd = changed & (kDesiredPoints | kReferenceAprioriPoints);
  const bool new_G_r = changed & (kReferencePoints | kReferenceAprioriPoints);
  const auto fail = [&h](const char* name, HomographyStatus status) {
    h.status = RegulationStatus::kBadHomography;
    h.detail = std::string(name) + ": " + toString(status);
    return h;
  };

  // Eqs. (32)-(33): p_i ~ G p*_i, p_rd,i ~ G_rd p*_r,i, p*_r,i ~ G_r p*_i.
  if (new_G) {
    const HomographyResult G = estimateHomography(points.reference_px, points.uav_px);
    if (!G.ok()) return fail("G", G.status);
    h.G = G.G;
  }
  if (new_G_rd) {
    const HomographyResult G_rd = estimateHomography(points.reference_apriori_px, points.desired_px);
    if (!G_rd.ok()) return fail("G_rd", G_rd.status);
    h.G_rd = G_rd.G;
  }
  if (new_G_r) {
    const HomographyResult G_r = estimateHomography(points.reference_px, points.reference_apriori_px);
    if (!G_r.ok()) return fail("G_r", G_r.status);
    h.G_r = G_r.G;
  }
  const Points2 m_star = normalizedPoints(points.reference_px, A);
  const Points2 m_star_r = normalizedPoints(points.reference_apriori_px, A);
  Eigen::Vector3d n_star_r = R_star_r.col(2);
  if (n_star_r.dot(m_star_r.front().homogeneous()) < 0) n_star_r = -n_star_r;  // toward the plane

  // Eq. (24): H_r = R_r + x_hr n*ᵀ, from I to I_R. R*_r (Remark 1) gives π*'s normal in I_R, n*_r; the
  // inverse H_r⁻¹ = R_rᵀ + t' n*_rᵀ is then decomposed with that known normal, which stays well posed when
  // the camera is near I_R (a free decomposition's normal degrades as the translation shrinks). Then
  // n* = R_rᵀ n*_r and x_hr = (H_r - R_r) n*.
  if (new_G_r) {
    Eigen::Matrix3d H_r = euclideanHomography(h.G_r, A, A);
    if (H_r.row(2).dot(m_star.front().homogeneous()) < 0) H_r = -H_r;
    const HomographySolution inverse = decomposeHomographyWithNormal(H_r.inverse(), n_star_r, m_star_r);
    HomographySolution r;
    r.R = inverse.R.transpose();
    r.n = r.R.transpose() * n_star_r;
    r.t = (H_r - r.R) * r.n;
    r.positive_depth = true;
    h.H_r.H = H_r;
    h.H_r.solutions = {r};
    h.H_r.chosen = 0;
    h.H_r.margin_rad = std::numeric_limits<double>::infinity();
    h.H_r.depth_ratios = depthRatios(H_r, m_star);
    h.H_r.status = DecompositionStatus::kOk;
  }

  // Eq. (22): H = R̄ + x_h n*ᵀ within I (π* to π, which share n*), and eq. (23): H_rd = R̄_rd + x_hrd n*_rᵀ
  // within I_R. The normals are known (n* from H_r, n*_r from R*_r), and the shift between the parallel
  // planes runs mostly along that normal, where a free decomposition's two solutions merge: decompose
  // with the known normal instead.
  const auto decomposeKnownNormal = [](const Eigen::Matrix3d& H, const Eigen::Vector3d& n, const Points2& m_a) {
    HomographyDecomposition d;
    d.solutions = {decomposeHomographyWithNormal(H, n, m_a)};
    d.H = d.solutions.front().R + d.solutions.front().t * d.solutions.front().n.transpose();
    d.depth_ratios = depthRatios(d.H, m_a);
    d.chosen = 0;
    d.margin_rad = std::numeric_limits<double>::infinity();
    d.status = DecompositionStatus::kOk;
    return d;
  };
  if (new_G || new_G_r) h.H = decomposeKnownNormal(euclideanHomography(h.G, A, A), h.H_r.best().n, m_star);
  if (new_G_rd) h.H_rd = decomposeKnownNormal(euclideanHomography(h.G_rd, A, A), n_star_r, m_star_r);
  h.status = RegulationStatus::kOk;
  h.detail.clear();
  return h;
}

RegulationError regulationErrorFromHomographies(const UavHomographies& h, const UavImagePoints& points,
                                                const Eigen::Matrix3d& A, const Eigen::Matrix3d& R_star_r, bool level) {
  RegulationError e;
  e.status = h.status;
  e.detail = h.detail;
  if (!h.ok()) return e;
  const auto single = [](const HomographyDecomposition& d) { return d.ok() && d.chosen >= 0 && !d.depth_ratios.empty(); };
  if (!single(h.H) || !single(h.H_rd) || !single(h.H_r) || points.uav_px.empty() || points.reference_px.empty() ||
      points.desired_px.empty()) {
    e.status = RegulationStatus::kBadDecomposition;
    e.detail = "a decomposition or point 1 is missing";
    return e;
  }
  e.G = h.G;
  e.G_rd = h.G_rd;
  e.G_r = h.G_r;
  e.H = h.H;
  e.H_rd = h.H_rd;
  e.H_r = h.H_r;
  const HomographySolution& r = h.H_r.best();
  const Eigen::Vector3d n_star = r.n;
  const auto point1 = [&A](const Points2& px) { return normalizedPoints({px.front()}, A).front(); };
  const Eigen::Vector3d m1 = point1(points.uav_px).homogeneous();
  const Eigen::Vector3d m1_star = point1(points.reference_px).homogeneous();
  const Eigen::Vector2d m_rd1 = point1(points.desired_px);

  // Eq. (11) with Remark 1: R_r = R*_r R*ᵀ gives R*; R̄ = R R*ᵀ gives R; R̄_rd = R_rd R*_rᵀ gives R_rd.
  e.R_r = r.R;
  e.R_bar = level ? nearestRotationAbout(e.H.best().R, n_star) : e.H.best().R;
  e.R_bar_rd = level ? nearestRotationAbout(e.H_rd.best().R, e.H_rd.best().n) : e.H_rd.best().R;
  e.R_star = e.R_r.transpose() * R_star_r;
  e.R = e.R_bar * e.R_star;
  e.R_rd = e.R_bar_rd * R_star_r;
  e.R_prime = R_star_r * e.R_star.transpose() * e.R;  // R' = R*_r R*ᵀ R: F to I_R

  // Depth ratios of point 1: α_1 = z*_1/z_1 (22), α_r1 = z*_1/z*_r1 (24), α_rd1 = z*_r1/z_rd1 (23).
  e.alpha_1 = e.H.depth_ratios.front();
  e.alpha_r1 = e.H_r.depth_ratios.front();
  e.alpha_rd1 = e.H_rd.depth_ratios.front();

  // Eq. (25) and the appendix (42)-(45): H̄_r = R_r + x_hr α_1 (n*ᵀ m*_1 / n*ᵀ m_1) n*ᵀ maps m_1 to m'_1.
  e.H_bar_r = e.R_r + r.t * (e.alpha_1 * n_star.dot(m1_star) / n_star.dot(m1)) * n_star.transpose();
  const Eigen::Vector3d carried = e.H_bar_r * m1;
  e.depth_ratio_1 = carried.z();  // eq. (27): z'_1 / z_1
  e.m_prime_1 = carried / carried.z();

  // Eqs. (39)-(41). The composite depth ratio of (40) is z*_r1 / z'_1 = (z_1/z'_1)(α_1/α_r1).
  const double alpha_prime_1 = e.alpha_1 / (e.depth_ratio_1 * e.alpha_r1);
  e.m_e << e.m_prime_1.x(), e.m_prime_1.y(), -std::log(alpha_prime_1);
  e.m_erd << m_rd1.x(), m_rd1.y(), -std::log(e.alpha_rd1);
  e.e_v = e.m_e - e.m_erd;
  e.e_w = rotationError(e.R_prime, e.R_rd);
  e.status = RegulationStatus::kOk;
  return e;
}

RegulationError regulationErrorFromImages(const UavImagePoints& points, const Eigen::Matrix3d& A,
                                          const Eigen::Matrix3d& R_star_r, bool level) {
  return regulationErrorFromHomographies(uavHomographies(points, A, R_star_r), points, A, R_star_r, level);
}

TrueRegulationError regulationErrorFromGeometry(const Pose& T_IR_F, const Pose& T_IR_Fd, const Pose& T_IR_Fstar,
                                                const Eigen::Vector3d& s_11, const Eigen::Vector3d& s_21) {
  TrueRegulationError truth;
  truth.R_prime = T_IR_F.linear();
  truth.R_rd = T_IR_Fd.linear();
  const Eigen::Vector3d m_bar_prime = T_IR_F * s_11;  // m̄'_1
  const Eigen::Vector3d m_bar_rd = T_IR_Fd * s_11;    // m̄_rd1
  const double z_star_r = (T_IR_Fstar * s_21).z();    // z*_r1
  const Eigen::Vector3d m_e(m_bar_prime.x() / m_bar_prime.z(), m_bar_prime.y() / m_bar_prime.z(),
                            std::log(m_bar_prime.z() / z_star_r));
  const Eigen::Vector3d m_erd(m_bar_rd.x() / m_bar_rd.z(), m_bar_rd.y() / m_bar_rd.z(),
                              std::log(m_bar_rd.z() / z_star_r));
  truth.e_v = m_e - m_erd;
  truth.e_w = rotationError(truth.R_prime, truth.R_rd);
  return truth;
}

}  // namespace daisy::geometry::uav
