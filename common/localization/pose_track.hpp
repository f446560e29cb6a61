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

#include <Eigen/Core>
#include <cstdint>
#include <optional>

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
};

class PoseTrack {
 public:
  explicit PoseTrack(TrackOptions options = {});

  /// Checks the fix T_G_V (covariance over (δt, δθ) in G) at `stamp_ns` against the track and takes it
  /// unless it is an outlier.
  TrackCheck update(std::int64_t stamp_ns, const Pose& T_G_V, const Matrix6& covariance);

  /// The track's pose at its last fix, when it has one.
  std::optional<Pose> pose() const;
  const TrackOptions& options() const { return options_; }

  /// One filter (the track, or the candidate that may replace it).
  struct Filter {
    std::int64_t stamp_ns = 0;
    Pose T = Pose::Identity();
    Eigen::Matrix<double, 6, 1> velocity = Eigen::Matrix<double, 6, 1>::Zero();  ///< (v, ω) in G
    Eigen::MatrixXd P;  ///< over (δ_F, δu_F)
  };

 private:
  Filter start(std::int64_t stamp_ns, const Pose& T_G_V, const Matrix6& covariance) const;
  /// d² of the fix against `filter` predicted to `stamp_ns`; with `take`, the filter takes the fix.
  double check(Filter& filter, std::int64_t stamp_ns, const Pose& T_G_V, const Matrix6& covariance,
               bool take) const;

  TrackOptions options_;
  double gate_ = 0;
  std::optional<Filter> track_;
  std::optional<Filter> candidate_;
  int candidate_fixes_ = 0;
};

}  // namespace daisy::localization
