#pragma once
/// Dead reckoning on a vehicle's wheel odometry (daisy/vehicle/odometry) between two instants.
///
/// Each sample carries T_O_V, the odometry's own pose of V in its frame O, and the covariance Σ of the
/// twist over the interval since the previous sample. The motion between consecutive samples,
/// D = T_O_V(a)⁻¹ T_O_V(b), is taken with an error on the right, in V at b: D_true = D exp(ε),
/// ε = (ρ, φ) ~ N(0, Σ Δt²), the intervals independent (a lost sample makes one longer interval, whose
/// Σ Δt² is larger than the two it replaces: conservative).
///
/// Carried into G from a pose T_G_V(from) with covariance P (left perturbation in G,
/// localization/pose_jacobians.hpp): T_G_V(to) = T_G_V(from) D_1 ⋯ D_k and
///   P(to) = J_0 P J_0ᵀ + Σ_i J_i A_i (Σ_i Δt_i²) A_iᵀ J_iᵀ,
/// with A_i = diag(R_G_Vi, R_G_Vi) (cameraToWorldJacobian) taking ε_i from V_i to G and J_i = composeJacobian(T_G_Vi, T_G_V(to))
/// carrying it to the end (a heading error at V_i moves every later position sideways).
/// An end between two samples takes the fraction s of that interval's motion (geodesic) and s² of its
/// covariance; an end up to `max_extrapolation_ns` past the newest sample continues its twist.

#include <cstdint>
#include <deque>
#include <optional>

#include "localization/pose_jacobians.hpp"

namespace daisy::localization {

struct OdometrySample {
  std::int64_t stamp_ns = 0;
  Pose T_O_V = Pose::Identity();
  /// Of the twist (v, ω) in V over the interval since the previous sample ((m/s)², (rad/s)²).
  Matrix6 twist_covariance = Matrix6::Zero();
};

struct OdometryOptions {
  /// Samples older than this before the newest are forgotten.
  std::int64_t keep_ns = 30'000'000'000;
  /// How far past the newest sample (or before the oldest) an end may lie.
  std::int64_t max_extrapolation_ns = 200'000'000;
  /// A longer interval between two samples (the odometry stopped) is not bridged.
  std::int64_t max_interval_ns = 1'000'000'000;
};

/// A pose carried along the odometry.
struct DeadReckoned {
  Pose T_G_V = Pose::Identity();
  Matrix6 covariance = Matrix6::Zero();
  /// V's velocity in G over the last interval reached (linear, angular) and its covariance.
  Eigen::Matrix<double, 6, 1> velocity_G = Eigen::Matrix<double, 6, 1>::Zero();
  Matrix6 velocity_covariance = Matrix6::Zero();
};

class OdometryHistory {
 public:
  explicit OdometryHistory(OdometryOptions options = {});

  /// Keeps the sample; false (and nothing kept) when it is not newer than the newest.
  bool add(const OdometrySample& sample);
  bool empty() const { return samples_.empty(); }

  /// T_G_V (covariance P) at `from_ns` carried to `to_ns` (> from_ns); nullopt when the samples do not
  /// span the interval (within the extrapolation allowed) or leave a gap in it.
  std::optional<DeadReckoned> carry(const Pose& T_G_V, const Matrix6& P, std::int64_t from_ns,
                                    std::int64_t to_ns) const;

 private:
  /// T_O_V at `stamp_ns` and the covariance of the motion from the interval's start to it (in V at it),
  /// with the index of the sample that ends the interval it falls in.
  struct Point {
    Pose T_O_V = Pose::Identity();
    std::size_t interval_end = 0;
    double fraction = 1;  ///< of that interval's motion up to stamp_ns (> 1: extrapolated)
  };
  std::optional<Point> locate(std::int64_t stamp_ns) const;

  OdometryOptions options_;
  std::deque<OdometrySample> samples_;
};

}  // namespace daisy::localization
