#pragma once
/// The information-weighted mean of several estimates of one pose, with a χ² gate against a wrong one
/// (a wrong decomposition candidate, a misread target). On the manifold at the first estimate T_0, over
/// the free degrees of freedom F (x, y, yaw of a ground vehicle; all six of an air vehicle), with
/// δ_i = (T_i ⊖ T_0)_F and Λ_i = (Σ_i,FF + εI)⁻¹:
///   Λ = Σ_i Λ_i,  δ̄ = Λ⁻¹ Σ_i Λ_i δ_i,  T = exp(δ̄) T_0,  Σ = Λ⁻¹.
/// With three or more estimates, the one with the largest d²_i = (δ_i - δ̄)ᵀ Λ_i (δ_i - δ̄) above the gate
/// (χ²_|F| at 99.9%) is dropped once and the mean taken again over the rest. Two estimates that disagree
/// cannot say which is wrong, so both stay.

#include <Eigen/Core>
#include <vector>

#include "geometry/camera.hpp"
#include "localization/pose_jacobians.hpp"

namespace daisy::localization {

/// χ² quantiles at 99.9% for 3 and 6 degrees of freedom.
inline constexpr double kChi2Gate3Dof = 16.27;
inline constexpr double kChi2Gate6Dof = 22.46;
/// Added to each block's diagonal before inversion (a planar covariance has exact zeros elsewhere).
inline constexpr double kInformationRegularization = 1e-12;

struct PoseWithCovariance {
  Pose T = Pose::Identity();
  Matrix6 covariance = Matrix6::Zero();  ///< over (δt, δθ) in G
};

struct GatedMean {
  Pose T = Pose::Identity();
  /// Σ over the free degrees of freedom, zero elsewhere.
  Matrix6 covariance = Matrix6::Zero();
  /// Per input, whether it took part (false: dropped by the gate).
  std::vector<bool> kept;
  bool valid() const { return !kept.empty(); }
};

/// The gated mean of `estimates` (not empty) over x, y, yaw (`planar`) or all six degrees of freedom.
/// A planar mean is projected on the plane of motion (z = 0, level). Empty `kept` for no input.
GatedMean gatedMean(const std::vector<PoseWithCovariance>& estimates, bool planar);

/// d² = rᵀ (Σ_a + Σ_b)⁻¹ r with r = (a ⊖ b)_F: how far two independent estimates of one pose are apart
/// in their own uncertainty, over x, y, yaw (`planar`) or all six degrees of freedom. Above
/// kChi2Gate3Dof (kChi2Gate6Dof) they disagree at 99.9%.
double disagreement(const PoseWithCovariance& a, const PoseWithCovariance& b, bool planar);

}  // namespace daisy::localization
