#include "localization/odometry.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "geometry/rotation.hpp"

namespace daisy::localization {
namespace {

/// SO(3)'s left Jacobian V(φ) = I + (1 - cos θ)/θ² [φ]x + (θ - sin θ)/θ³ [φ]x², which takes a twist's
/// linear part to the translation of its exponential.
Eigen::Matrix3d leftJacobian(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const Eigen::Matrix3d W = geometry::skew(phi);
  if (theta < 1e-6) return Eigen::Matrix3d::Identity() + 0.5 * W + W * W / 6.0;
  return Eigen::Matrix3d::Identity() + (1 - std::cos(theta)) / (theta * theta) * W +
         (theta - std::sin(theta)) / (theta * theta * theta) * W * W;
}

/// The fraction s of the motion D at a constant twist, exp(s log D) on SE(3): exact along an arc, and
/// past it (s > 1) the arc continued.
Pose partial(const Pose& D, double s) {
  const Eigen::Vector3d phi = geometry::logSO3(D.linear());
  const Eigen::Vector3d rho = leftJacobian(phi).inverse() * D.translation();
  Pose out = Pose::Identity();
  out.linear() = geometry::expSO3(s * phi);
  out.translation() = leftJacobian(s * phi) * (s * rho);
  return out;
}

double seconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }

}  // namespace

OdometryHistory::OdometryHistory(OdometryOptions options) : options_(options) {}

bool OdometryHistory::add(const OdometrySample& sample) {
  if (!samples_.empty() && sample.stamp_ns <= samples_.back().stamp_ns) return false;
  samples_.push_back(sample);
  while (samples_.size() > 2 && sample.stamp_ns - samples_[1].stamp_ns > options_.keep_ns) samples_.pop_front();
  return true;
}

std::optional<OdometryHistory::Point> OdometryHistory::locate(std::int64_t stamp_ns) const {
  if (samples_.size() < 2) return std::nullopt;
  std::size_t k = 0;  // the sample that ends the interval holding stamp_ns
  if (stamp_ns < samples_.front().stamp_ns) {
    if (samples_.front().stamp_ns - stamp_ns > options_.max_extrapolation_ns) return std::nullopt;
    k = 1;
  } else if (stamp_ns > samples_.back().stamp_ns) {
    if (stamp_ns - samples_.back().stamp_ns > options_.max_extrapolation_ns) return std::nullopt;
    k = samples_.size() - 1;
  } else {
    const auto it = std::lower_bound(samples_.begin() + 1, samples_.end(), stamp_ns,
                                     [](const OdometrySample& s, std::int64_t t) { return s.stamp_ns < t; });
    k = static_cast<std::size_t>(it - samples_.begin());
  }
  const OdometrySample& a = samples_[k - 1];
  const OdometrySample& b = samples_[k];
  Point p;
  p.interval_end = k;
  p.fraction = static_cast<double>(stamp_ns - a.stamp_ns) / static_cast<double>(b.stamp_ns - a.stamp_ns);
  p.T_O_V = a.T_O_V * partial(a.T_O_V.inverse() * b.T_O_V, p.fraction);
  return p;
}

std::optional<DeadReckoned> OdometryHistory::carry(const Pose& T_G_V, const Matrix6& P, std::int64_t from_ns,
                                                   std::int64_t to_ns) const {
  if (to_ns <= from_ns) return std::nullopt;
  const auto a = locate(from_ns);
  const auto b = locate(to_ns);
  if (!a || !b) return std::nullopt;
  for (std::size_t k = a->interval_end; k <= b->interval_end; ++k)
    if (samples_[k].stamp_ns - samples_[k - 1].stamp_ns > options_.max_interval_ns) return std::nullopt;

  // The pose at the end of each piece of the path (an interval, or the part of one the ends cut) and the
  // covariance of that piece's motion error, in V at its end.
  struct Piece {
    Pose T_G_V;
    Matrix6 covariance;
  };
  std::vector<Piece> pieces;
  Pose T = T_G_V;
  Pose at_O = a->T_O_V;
  for (std::size_t k = a->interval_end; k <= b->interval_end; ++k) {
    const bool last = k == b->interval_end;
    const Pose end_O = last ? b->T_O_V : samples_[k].T_O_V;
    const double share = (last ? b->fraction : 1.0) - (k == a->interval_end ? a->fraction : 0.0);
    const double dt = seconds(samples_[k].stamp_ns - samples_[k - 1].stamp_ns) * share;
    T = T * (at_O.inverse() * end_O);
    pieces.push_back({T, samples_[k].twist_covariance * dt * dt});
    at_O = end_O;
  }

  DeadReckoned out;
  out.T_G_V = T;
  const Matrix6 J0 = composeJacobian(T_G_V, T);
  out.covariance = J0 * P * J0.transpose();
  for (const Piece& piece : pieces) {
    const Matrix6 JA = composeJacobian(piece.T_G_V, T) * cameraToWorldJacobian(piece.T_G_V);
    out.covariance += JA * piece.covariance * JA.transpose();
  }
  out.covariance = symmetric(out.covariance);

  // The velocity of the last interval reached, in G at the end.
  const OdometrySample& s0 = samples_[b->interval_end - 1];
  const OdometrySample& s1 = samples_[b->interval_end];
  const Pose D = s0.T_O_V.inverse() * s1.T_O_V;
  const double dt = seconds(s1.stamp_ns - s0.stamp_ns);
  const Matrix6 A = cameraToWorldJacobian(T);
  Eigen::Matrix<double, 6, 1> twist;
  twist << D.translation() / dt, geometry::logSO3(D.linear()) / dt;
  out.velocity_G = A * twist;
  out.velocity_covariance = symmetric(A * s1.twist_covariance * A.transpose());
  return out;
}

}  // namespace daisy::localization
