#include "localization/pose_track.hpp"

#include <Eigen/Dense>
#include <algorithm>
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

/// M with its free block (rows and columns `axes`) replaced by `block`.
Matrix6 withFreeBlock(Matrix6 M, const Eigen::MatrixXd& block, const std::vector<int>& axes) {
  for (std::size_t i = 0; i < axes.size(); ++i)
    for (std::size_t j = 0; j < axes.size(); ++j)
      M(axes[i], axes[j]) = block(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
  return M;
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

PoseTrack::PoseTrack(TrackOptions options) : options_(options), odometry_(options.odometry) {
  gate_ = options_.gate > 0 ? options_.gate : (options_.planar ? kChi2Gate3Dof : kChi2Gate6Dof);
}

std::optional<Pose> PoseTrack::pose() const {
  if (!track_) return std::nullopt;
  return track_->T;
}

std::optional<CoastedPose> PoseTrack::filtered() const {
  if (!track_) return std::nullopt;
  const std::vector<int> axes = freeAxes(options_.planar);
  const auto k = static_cast<Eigen::Index>(axes.size());
  CoastedPose out;
  out.T_G_V = track_->T;
  out.covariance = withFreeBlock(track_->fix_covariance, track_->P.topLeftCorner(k, k), axes);
  return out;
}

std::optional<double> PoseTrack::distance2(std::int64_t stamp_ns, const Pose& T_G_V,
                                           const Matrix6& covariance) const {
  if (!track_ || !continues(*track_, stamp_ns)) return std::nullopt;
  Filter f = *track_;
  return check(f, stamp_ns, T_G_V, covariance, false);
}

PoseTrack::Filter PoseTrack::start(std::int64_t stamp_ns, const Pose& T_G_V, const Matrix6& covariance) const {
  const std::vector<int> axes = freeAxes(options_.planar);
  const auto k = static_cast<Eigen::Index>(axes.size());
  Filter f;
  f.stamp_ns = stamp_ns;
  f.T = T_G_V;
  f.fix_covariance = covariance;
  f.P = Eigen::MatrixXd::Zero(2 * k, 2 * k);
  f.P.topLeftCorner(k, k) = freeBlock(covariance, axes);
  for (Eigen::Index i = 0; i < k; ++i) {
    const bool rotation = isRotationAxis(axes[static_cast<std::size_t>(i)]);
    const double sigma = rotation ? options_.turn_rate_sigma_radps : options_.speed_sigma_mps;
    f.P(k + i, k + i) = sigma * sigma;
  }
  return f;
}

std::optional<PoseTrack::Prediction> PoseTrack::predictByOdometry(const Filter& filter, std::int64_t stamp_ns) const {
  if (stamp_ns - filter.stamp_ns > options_.max_odometry_coast_ns) return std::nullopt;
  const std::vector<int> axes = freeAxes(options_.planar);
  const auto k = static_cast<Eigen::Index>(axes.size());
  const Matrix6 P = withFreeBlock(filter.fix_covariance, filter.P.topLeftCorner(k, k), axes);
  const auto carried = odometry_.carry(filter.T, P, filter.stamp_ns, stamp_ns);
  if (!carried) return std::nullopt;
  Prediction out;
  out.T = carried->T_G_V;
  out.P = Eigen::MatrixXd::Zero(2 * k, 2 * k);
  out.P.topLeftCorner(k, k) = freeBlock(carried->covariance, axes);
  out.P.bottomRightCorner(k, k) = freeBlock(carried->velocity_covariance, axes);
  out.velocity = carried->velocity_G;
  out.from_odometry = true;
  return out;
}

bool PoseTrack::continues(const Filter& filter, std::int64_t stamp_ns) const {
  if (stamp_ns <= filter.stamp_ns) return false;
  if (stamp_ns - filter.stamp_ns <= options_.max_gap_ns) return true;
  return predictByOdometry(filter, stamp_ns).has_value();
}

PoseTrack::Prediction PoseTrack::predict(const Filter& filter, std::int64_t stamp_ns) const {
  if (auto odometry = predictByOdometry(filter, stamp_ns)) return *odometry;
  const std::vector<int> axes = freeAxes(options_.planar);
  const auto k = static_cast<Eigen::Index>(axes.size());
  const double dt = static_cast<double>(stamp_ns - filter.stamp_ns) * 1e-9;
  // Constant velocity in G.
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
  Prediction out;
  out.T = predicted;
  out.P = Phi * filter.P * Phi.transpose() + Q;
  out.velocity = filter.velocity;
  return out;
}

void PoseTrack::remember(std::int64_t stamp_ns, const Pose& T_G_V, bool restart) {
  if (restart) recent_.clear();
  recent_.emplace_back(stamp_ns, T_G_V);
  while (recent_.size() > 1 && stamp_ns - recent_.front().first > options_.coast_window_ns) recent_.pop_front();
}

namespace {

using Vector6 = Eigen::Matrix<double, 6, 1>;

/// x(τ) = a + b τ by least squares on each axis, and the χ² of the residuals against `variance`.
struct LineFit {
  Vector6 a = Vector6::Zero(), b = Vector6::Zero();
  double chi2 = 0;
  bool ok = false;
};

LineFit fitLine(const std::vector<double>& tau, const std::vector<Vector6>& x, std::size_t first,
                const Vector6& variance, const std::vector<int>& axes) {
  LineFit fit;
  double s_tau = 0, s_tau2 = 0;
  Vector6 s_x = Vector6::Zero(), s_taux = Vector6::Zero();
  for (std::size_t i = first; i < x.size(); ++i) {
    s_tau += tau[i];
    s_tau2 += tau[i] * tau[i];
    s_x += x[i];
    s_taux += tau[i] * x[i];
  }
  const double n = static_cast<double>(x.size() - first);
  const double det = n * s_tau2 - s_tau * s_tau;
  if (n < 3 || det <= 0) return fit;
  fit.b = (n * s_taux - s_tau * s_x) / det;
  fit.a = (s_x - fit.b * s_tau) / n;
  for (std::size_t i = first; i < x.size(); ++i) {
    const Vector6 r = x[i] - fit.a - fit.b * tau[i];
    for (int axis : axes) fit.chi2 += r(axis) * r(axis) / variance(axis);
  }
  fit.ok = true;
  return fit;
}

}  // namespace

std::optional<Pose> PoseTrack::fittedPose(std::int64_t stamp_ns) const {
  if (recent_.size() < 3) return std::nullopt;
  // Each free axis of (t, log(R R_last⁻¹)) against τ = t - t_last.
  const Pose& last = recent_.back().second;
  const std::int64_t t_last = recent_.back().first;
  std::vector<double> tau;
  std::vector<Vector6> x;
  for (const auto& [stamp, T] : recent_) {
    tau.push_back(static_cast<double>(stamp - t_last) * 1e-9);
    Vector6 v;
    v << T.translation(), geometry::logSO3(T.linear() * last.linear().transpose());
    x.push_back(v);
  }
  // The fixes' noise, floored at 1 mm and 1 mrad: exact fixes would call every rounding error a bend.
  Vector6 variance = track_->fix_covariance.diagonal();
  for (int axis = 0; axis < 6; ++axis) variance(axis) = std::max(variance(axis), 1e-6);
  const std::vector<int> axes = freeAxes(options_.planar);
  // A window that spans a change of velocity (a start, a stop, a turn) does not fit a line: its older
  // half is dropped until the rest fits (χ² within its mean plus four standard deviations).
  LineFit fit;
  for (std::size_t first = 0; x.size() - first >= 3; first += (x.size() - first) / 2) {
    fit = fitLine(tau, x, first, variance, axes);
    const double dof = static_cast<double>(axes.size() * (x.size() - first - 2));
    if (fit.ok && fit.chi2 <= dof + 4 * std::sqrt(2 * dof)) break;
    fit.ok = false;
  }
  if (!fit.ok) return std::nullopt;
  const double dt = static_cast<double>(stamp_ns - t_last) * 1e-9;
  const Vector6 at = fit.a + fit.b * dt;
  Pose out = last;
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  for (int axis : axes) {
    if (isRotationAxis(axis)) {
      w(axis - 3) = at(axis);
    } else {
      out.translation()(axis) = at(axis);
    }
  }
  out.linear() = geometry::expSO3(w) * last.linear();
  return out;
}

std::optional<CoastedPose> PoseTrack::coast(std::int64_t stamp_ns) const {
  if (!track_ || stamp_ns <= track_->stamp_ns) return std::nullopt;
  const std::int64_t since = stamp_ns - track_->stamp_ns;
  auto odometry = predictByOdometry(*track_, stamp_ns);
  if (!odometry && since > std::min(options_.max_coast_ns, options_.max_gap_ns)) return std::nullopt;
  const Prediction p = odometry ? *odometry : predict(*track_, stamp_ns);
  const std::vector<int> axes = freeAxes(options_.planar);
  CoastedPose out;
  out.T_G_V = odometry ? p.T : fittedPose(stamp_ns).value_or(p.T);
  const auto k = static_cast<Eigen::Index>(axes.size());
  out.covariance = withFreeBlock(track_->fix_covariance, p.P.topLeftCorner(k, k), axes);
  out.since_fix_ns = since;
  return out;
}

double PoseTrack::check(Filter& filter, std::int64_t stamp_ns, const Pose& T_G_V, const Matrix6& covariance,
                        bool take) const {
  const std::vector<int> axes = freeAxes(options_.planar);
  const auto k = static_cast<Eigen::Index>(axes.size());
  const Prediction prediction = predict(filter, stamp_ns);
  const Pose& predicted = prediction.T;
  const Eigen::MatrixXd& P = prediction.P;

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
    filter.velocity(axis) = prediction.velocity(axis) + e(k + i);
  }
  filter.T = predicted;
  filter.T.translation() += delta.head<3>();
  filter.T.linear() = geometry::expSO3(delta.tail<3>()) * predicted.linear();
  filter.stamp_ns = stamp_ns;
  filter.fix_covariance = covariance;
  return d2;
}

TrackCheck PoseTrack::update(std::int64_t stamp_ns, const Pose& T_G_V, const Matrix6& covariance) {
  const auto fresh = [&](const std::optional<Filter>& f) { return f && continues(*f, stamp_ns); };
  TrackCheck out;
  if (track_ && stamp_ns > track_->stamp_ns) {
    // Against what a coast would have published.
    const Prediction p = predict(*track_, stamp_ns);
    const Pose predicted = p.from_odometry ? p.T : fittedPose(stamp_ns).value_or(p.T);
    out.since_fix_ns = stamp_ns - track_->stamp_ns;
    out.correction_m = (T_G_V.translation() - predicted.translation()).norm();
    out.correction_rad = geometry::rotationAngle(T_G_V.linear() * predicted.linear().transpose());
  }
  if (!fresh(track_)) {
    track_ = start(stamp_ns, T_G_V, covariance);
    candidate_.reset();
    candidate_fixes_ = 0;
    remember(stamp_ns, T_G_V, true);
    out.decision = TrackDecision::kStarted;
    return out;
  }
  Filter taken = *track_;
  out.mahalanobis2 = check(taken, stamp_ns, T_G_V, covariance, true);
  if (out.mahalanobis2 <= gate_) {
    track_ = std::move(taken);
    candidate_.reset();
    candidate_fixes_ = 0;
    remember(stamp_ns, T_G_V, false);
    out.decision = TrackDecision::kConsistent;
    return out;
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
      candidate_recent_.clear();
    }
  } else {
    candidate_ = start(stamp_ns, T_G_V, covariance);
    candidate_fixes_ = 1;
    candidate_recent_.clear();
  }
  candidate_recent_.emplace_back(stamp_ns, T_G_V);
  if (candidate_fixes_ >= options_.reinitialise_after) {
    track_ = std::move(candidate_);
    candidate_.reset();
    candidate_fixes_ = 0;
    recent_ = std::move(candidate_recent_);
    candidate_recent_.clear();
    out.decision = TrackDecision::kReinitialised;
    return out;
  }
  out.decision = TrackDecision::kOutlier;
  return out;
}

}  // namespace daisy::localization
