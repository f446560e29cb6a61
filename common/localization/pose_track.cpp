#include "localization/pose_track.hpp"

#include <Eigen/Dense>
#include <vector>

#include "geometry/rotation.hpp"
#include "localization/gated_mean.hpp"

namespace daisy::localization {
namespace {

std::vector<int> freeAxes(bool planar) {
  if (planar) return {0, 1, 5};
  return {0, 1, 2, 3, 4, 5};
}

bool isRotationAxis(int axis) { return axis >= 3; }

/// (T_f ⊖ T)_F: the left perturbation (δt, δθ) in G that takes T to T_f, on the free axes.
Eigen::VectorXd innovation(const Pose& T_f, const Pose& T, const std::vector<int>& axes) {
  Eigen::Matrix<double, 6, 1> d;
  d << T_f.translation() - T.translation(), geometry::logSO3(T_f.linear() * T.linear().transpose());
  Eigen::VectorXd r(static_cast<Eigen::Index>(axes.size()));
  for (std::size_t i = 0; i < axes.size(); ++i) r(static_cast<Eigen::Index>(i)) = d(axes[i]);
  return r;
}

Eigen::MatrixXd freeBlock(const Matrix6& M, const std::vector<int>& axes) {
  const auto k = static_cast<Eigen::Index>(axes.size());
  Eigen::MatrixXd out(k, k);
  for (Eigen::Index i = 0; i < k; ++i)
    for (Eigen::Index j = 0; j < k; ++j) out(i, j) = M(axes[static_cast<std::size_t>(i)], axes[static_cast<std::size_t>(j)]);
  return out;
}

}  // namespace

const char* toString(TrackDecision decision) {
  switch (decision) {
    case TrackDecision::kStarted:
      return "started";
    case TrackDecision::kConsistent:
      return "consistent";
    case TrackDecision::kOutlier:
      return "outlier";
    case TrackDecision::kReinitialised:
      return "reinitialised";
  }
  return "outlier";
}

PoseTrack::PoseTrack(TrackOptions options) : options_(options) {
  gate_ = options_.gate > 0 ? options_.gate : (options_.planar ? kChi2Gate3Dof : kChi2Gate6Dof);
}

std::optional<Pose> PoseTrack::pose() const {
  if (!track_) return std::nullopt;
  return track_->T;
}

PoseTrack::Filter PoseTrack::start(std::int64_t stamp_ns, const Pose& T_G_V, const Matrix6& covariance) const {
  const std::vector<int> axes = freeAxes(options_.planar);
  const auto k = static_cast<Eigen::Index>(axes.size());
  Filter f;
  f.stamp_ns = stamp_ns;
  f.T = T_G_V;
  f.P = Eigen::MatrixXd::Zero(2 * k, 2 * k);
  f.P.topLeftCorner(k, k) = freeBlock(covariance, axes);
  for (Eigen::Index i = 0; i < k; ++i) {
    const bool rotation = isRotationAxis(axes[static_cast<std::size_t>(i)]);
    const double sigma = rotation ? options_.turn_rate_sigma_radps : options_.speed_sigma_mps;
    f.P(k + i, k + i) = sigma * sigma;
  }
  return f;
}

double PoseTrack::check(Filter& filter, std::int64_t stamp_ns, const Pose& T_G_V, const Matrix6& covariance,
                        bool take) const {
  const std::vector<int> axes = freeAxes(options_.planar);
  const auto k = static_cast<Eigen::Index>(axes.size());
  const double dt = static_cast<double>(stamp_ns - filter.stamp_ns) * 1e-9;

  // Predict: constant velocity in G.
  Pose predicted = filter.T;
  predicted.translation() += filter.velocity.head<3>() * dt;
  predicted.linear() = geometry::expSO3(filter.velocity.tail<3>() * dt) * filter.T.linear();
  Eigen::MatrixXd Phi = Eigen::MatrixXd::Identity(2 * k, 2 * k);
  Phi.topRightCorner(k, k) = dt * Eigen::MatrixXd::Identity(k, k);
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(2 * k, 2 * k);
  for (Eigen::Index i = 0; i < k; ++i) {
    const bool rotation = isRotationAxis(axes[static_cast<std::size_t>(i)]);
    const double sigma = rotation ? options_.angular_acceleration_sigma_radps2 : options_.acceleration_sigma_mps2;
    const double q = sigma * sigma;
    Q(i, i) = q * dt * dt * dt / 3;
    Q(i, k + i) = Q(k + i, i) = q * dt * dt / 2;
    Q(k + i, k + i) = q * dt;
  }
  const Eigen::MatrixXd P = Phi * filter.P * Phi.transpose() + Q;

  // Gate.
  const Eigen::VectorXd r = innovation(T_G_V, predicted, axes);
  const Eigen::MatrixXd R = freeBlock(covariance, axes);
  Eigen::MatrixXd S = P.topLeftCorner(k, k) + R;
  S += kInformationRegularization * Eigen::MatrixXd::Identity(k, k);
  const Eigen::LDLT<Eigen::MatrixXd> S_ldlt(S);
  const double d2 = r.dot(S_ldlt.solve(r));
  if (!take) return d2;

  // Take the fix (Joseph form keeps P symmetric positive semi-definite).
  const Eigen::MatrixXd K = S_ldlt.solve(P.leftCols(k).transpose()).transpose();  // P Hᵀ S⁻¹
  Eigen::MatrixXd IKH = Eigen::MatrixXd::Identity(2 * k, 2 * k);
  IKH.leftCols(k) -= K;
  filter.P = IKH * P * IKH.transpose() + K * R * K.transpose();
  const Eigen::VectorXd e = K * r;
  Eigen::Matrix<double, 6, 1> delta = Eigen::Matrix<double, 6, 1>::Zero();
  for (Eigen::Index i = 0; i < k; ++i) {
    const int axis = axes[static_cast<std::size_t>(i)];
    delta(axis) = e(i);
    filter.velocity(axis) += e(k + i);
  }
  filter.T = predicted;
  filter.T.translation() += delta.head<3>();
  filter.T.linear() = geometry::expSO3(delta.tail<3>()) * predicted.linear();
  filter.stamp_ns = stamp_ns;
  return d2;
}

TrackCheck PoseTrack::update(std::int64_t stamp_ns, const Pose& T_G_V, const Matrix6& covariance) {
  const auto fresh = [&](const std::optional<Filter>& f) {
    return f && stamp_ns > f->stamp_ns && stamp_ns - f->stamp_ns <= options_.max_gap_ns;
  };
  if (!fresh(track_)) {
    track_ = start(stamp_ns, T_G_V, covariance);
    candidate_.reset();
    candidate_fixes_ = 0;
    return {TrackDecision::kStarted, 0};
  }
  Filter taken = *track_;
  const double d2 = check(taken, stamp_ns, T_G_V, covariance, true);
  if (d2 <= gate_) {
    track_ = std::move(taken);
    candidate_.reset();
    candidate_fixes_ = 0;
    return {TrackDecision::kConsistent, d2};
  }
  // An outlier of the track: does it agree with the outliers before it?
  if (fresh(candidate_)) {
    Filter c = *candidate_;
    if (check(c, stamp_ns, T_G_V, covariance, true) <= gate_) {
      candidate_ = std::move(c);
      ++candidate_fixes_;
    } else {
      candidate_ = start(stamp_ns, T_G_V, covariance);
      candidate_fixes_ = 1;
    }
  } else {
    candidate_ = start(stamp_ns, T_G_V, covariance);
    candidate_fixes_ = 1;
  }
  if (candidate_fixes_ >= options_.reinitialise_after) {
    track_ = std::move(candidate_);
    candidate_.reset();
    candidate_fixes_ = 0;
    return {TrackDecision::kReinitialised, d2};
  }
  return {TrackDecision::kOutlier, d2};
}

}  // namespace daisy::localization
