#pragma once
/// A vehicle's track: the check that keeps a confident wrong pose (a planar-pose flip, a misread target, a
/// wrong decomposition candidate) from going out as the vehicle's pose.
///
/// A constant-velocity Kalman filter on the pose's free degrees of freedom F (x, y, yaw of a ground
/// vehicle; all six of an air vehicle), error state e = (δ_F, δu_F) with δ = (δt, δθ) the left perturbation
/// in G of the covariance convention and u = (v, ω) the velocity in G. Between fixes, with white-noise
/// acceleration of spectral density q (σ_a² for translations, σ_α² for rotations):
///   Φ = [I  Δt·I; 0  I],  Q = q ⊗ [Δt³/3  Δt²/2; Δt²/2  Δt],  P ← Φ P Φᵀ + Q
/// (Bar-Shalom, Li, Kirubarajan, "Estimation with Applications to Tracking and Navigation", 2001, §6.2).
/// A fix T_f with covariance Σ_f has the innovation r = (T_f ⊖ T̂)_F, S = P_δδ + Σ_f,FF and the squared
/// Mahalanobis distance d² = rᵀ S⁻¹ r. Above the gate (χ²_|F| at 99.9%) it is an outlier: not taken, not
/// published. Outliers that agree among themselves (each within the gate of a candidate track started at
/// the first of them) for `reinitialise_after` fixes in a row mean the vehicle really is elsewhere (carried
/// away, or the track began on a wrong fix): the track restarts from the candidate.
///
/// With no fix (no target in view, or an outlier) the pose coasts, for at most `max_coast_ns` after the
/// last fix, with the filter's covariance P_δδ grown by Q (what the motion model allows: the vehicle may
/// stop or turn). The filter's velocity follows every fix at this σ_a, so the coasted pose itself moves on
/// the least-squares line through the fixes of the last `coast_window_ns` (position and rotation, each
/// free axis against time; at 30 Hz and 2 mm of noise its velocity is good to about 4 mm/s instead of the
/// filter's several cm/s). The first fix after a coast says how far the coasted pose was from it.
///
/// With wheel odometry (addOdometry) spanning the time since the last fix, the odometry predicts instead
/// of the constant-velocity model: the pose is the last fix's carried along the odometry and P_δδ its
/// covariance grown by the odometry's (localization/odometry.hpp), the velocity the odometry's. A pose
/// then coasts, and a track bridges a gap, for up to `max_odometry_coast_ns`.

#include <Eigen/Core>
#include <cstdint>
#include <deque>
#include <optional>
#include <utility>

#include "localization/odometry.hpp"
#include "localization/pose_jacobians.hpp"

namespace daisy::localization {

struct TrackOptions {
  /// x, y, yaw (ground vehicle) or all six degrees of freedom.
  bool planar = true;
  /// σ of the white-noise acceleration. pose_track_test drives stops, a reversal and a U-turn as the
  /// simulator does (velocity steps of 0.5 m/s, a turn-rate step of 1 rad/s) at 30 Hz: the worst fix is at
  /// d² 4.4 of the gate's 16.3, and a fix about 5 cm or 5° off the prediction is an outlier.
  double acceleration_sigma_mps2 = 2.0;
  double angular_acceleration_sigma_radps2 = 4.0;
  /// The velocity's prior σ when a track starts (it is not known from one fix).
  double speed_sigma_mps = 2.0;
  double turn_rate_sigma_radps = 2.0;
  /// Squared Mahalanobis distance above which a fix is an outlier; 0: χ²_|F| at 99.9%.
  double gate = 0;
  /// Consecutive outliers that agree among themselves after which the track restarts from them.
  int reinitialise_after = 5;
  /// A longer gap between fixes (or a fix older than the last) starts the track again.
  std::int64_t max_gap_ns = 2'000'000'000;
  /// The longest a pose coasts without a fix (at most max_gap_ns: a coast never outlives its track).
  /// At the σ_a above, the coasted position's σ after 1 s is about 1.2 m, after 2 s 3.3 m.
  std::int64_t max_coast_ns = 1'000'000'000;
  /// The fixes the coasted pose's line is fitted to (at least three; fewer: the filter's velocity).
  std::int64_t coast_window_ns = 500'000'000;
  /// With odometry spanning it: the longest coast and the longest gap a track bridges. At the
  /// simulator's default odometry noise, 10 s at 0.5 m/s leave a position σ of about 5 cm.
  std::int64_t max_odometry_coast_ns = 10'000'000'000;
  OdometryOptions odometry;
};

/// What the track made of a fix.
enum class TrackDecision {
  kStarted,        ///< the first fix, or the first after a gap or a restarted stream: taken
  kConsistent,     ///< within the gate: taken
  kOutlier,        ///< outside the gate: not taken, not to be published
  kReinitialised,  ///< an outlier that completed `reinitialise_after` agreeing ones: the track restarts here
};
const char* toString(TrackDecision decision);
inline constexpr TrackDecision kTrackDecisions[] = {TrackDecision::kStarted, TrackDecision::kConsistent,
                                                    TrackDecision::kOutlier, TrackDecision::kReinitialised};
/// Whether the fix may go out as the vehicle's pose.
inline bool isTaken(TrackDecision decision) { return decision != TrackDecision::kOutlier; }

struct TrackCheck {
  TrackDecision decision = TrackDecision::kStarted;
  /// d² of the fix against the track's prediction (0 for a started track).
  double mahalanobis2 = 0;
  /// Time since the track's last fix and how far the fix is from the track's prediction (position m,
  /// rotation rad), when there was a track (also one too old to continue).
  std::int64_t since_fix_ns = 0;
  double correction_m = 0;
  double correction_rad = 0;
};

/// The pose coasted on the motion model at an instant without a fix.
struct CoastedPose {
  Pose T_G_V = Pose::Identity();
  Matrix6 covariance = Matrix6::Zero();  ///< over (δt, δθ) in G
  std::int64_t since_fix_ns = 0;
};

class PoseTrack {
 public:
  explicit PoseTrack(TrackOptions options = {});

  /// Checks the fix T_G_V (covariance over (δt, δθ) in G) at `stamp_ns` against the track and takes it
  /// unless it is an outlier.
  TrackCheck update(std::int64_t stamp_ns, const Pose& T_G_V, const Matrix6& covariance);
  /// A wheel odometry sample of the vehicle; false when not newer than the last one (ignored).
  bool addOdometry(const OdometrySample& sample) { return odometry_.add(sample); }

  /// The track's pose at its last fix, when it has one.
  std::optional<Pose> pose() const;
  /// The filter's estimate at its last fix (the fixes so far weighed by the motion model, not the last
  /// fix alone), its covariance P_δδ on the free axes; nullopt without a track.
  std::optional<CoastedPose> filtered() const;
  /// d² of a fix at `stamp_ns` against the track's prediction, without taking it; nullopt when the fix
  /// would not continue the track (none, too old, or not newer than its last fix).
  std::optional<double> distance2(std::int64_t stamp_ns, const Pose& T_G_V, const Matrix6& covariance) const;
  /// The coasted pose at `stamp_ns`: nullopt without a track, at or before its last fix, or more than
  /// max_coast_ns after it.
  std::optional<CoastedPose> coast(std::int64_t stamp_ns) const;
  const TrackOptions& options() const { return options_; }

  /// One filter (the track, or the candidate that may replace it).
  struct Filter {
    std::int64_t stamp_ns = 0;
    Pose T = Pose::Identity();
    Eigen::Matrix<double, 6, 1> velocity = Eigen::Matrix<double, 6, 1>::Zero();  ///< (v, ω) in G
    Eigen::MatrixXd P;  ///< over (δ_F, δu_F)
    /// The last fix's covariance: the axes the track does not estimate keep it.
    Matrix6 fix_covariance = Matrix6::Zero();
  };

 private:
  struct Prediction {
    Pose T = Pose::Identity();
    Eigen::MatrixXd P;
    Eigen::Matrix<double, 6, 1> velocity = Eigen::Matrix<double, 6, 1>::Zero();
    bool from_odometry = false;
  };
  /// The odometry's prediction when it spans (filter.stamp_ns, stamp_ns], else the constant-velocity one.
  Prediction predict(const Filter& filter, std::int64_t stamp_ns) const;
  std::optional<Prediction> predictByOdometry(const Filter& filter, std::int64_t stamp_ns) const;
  /// How long after `filter`'s last fix a fix at `stamp_ns` still continues it.
  bool continues(const Filter& filter, std::int64_t stamp_ns) const;
  /// The pose at `stamp_ns` on the line fitted to recent_, when it holds enough fixes.
  std::optional<Pose> fittedPose(std::int64_t stamp_ns) const;
  /// Keeps the taken fix for the coast's line; `restart` forgets the earlier ones.
  void remember(std::int64_t stamp_ns, const Pose& T_G_V, bool restart);
  Filter start(std::int64_t stamp_ns, const Pose& T_G_V, const Matrix6& covariance) const;
  /// d² of the fix against `filter` predicted to `stamp_ns`; with `take`, the filter takes the fix.
  double check(Filter& filter, std::int64_t stamp_ns, const Pose& T_G_V, const Matrix6& covariance,
               bool take) const;

  TrackOptions options_;
  double gate_ = 0;
  std::optional<Filter> track_;
  std::optional<Filter> candidate_;
  int candidate_fixes_ = 0;
  /// The track's fixes of the last coast_window_ns (the candidate's while it replaces the track).
  std::deque<std::pair<std::int64_t, Pose>> recent_;
  std::deque<std::pair<std::int64_t, Pose>> candidate_recent_;
  OdometryHistory odometry_;
};

}  // namespace daisy::localization
