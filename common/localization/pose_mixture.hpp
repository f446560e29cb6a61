#pragma once
/// One Gaussian for a pose that may be either of a few candidates (the two planar-pose solutions of a
/// target seen nearly face-on): the weighted mixture of the candidates, moment-matched on the left
/// perturbation in G. Mean exp(Σ wᵢ δᵢ) T₀ with δᵢ = Tᵢ ⊖ T₀, covariance Σ wᵢ (Σᵢ + (δᵢ - δ̄)(δᵢ - δ̄)ᵀ):
/// where the candidates disagree, the covariance spans them, so a choice the data cannot make is not
/// published as a confident pose (probabilistic data association, Bar-Shalom, Li, Kirubarajan 2001, §6.6).

#include <vector>

#include "localization/pose_jacobians.hpp"

namespace daisy::localization {

struct PoseCandidate {
  Pose T_G_V = Pose::Identity();
  Matrix6 covariance = Matrix6::Zero();  ///< over (δt, δθ) in G
  /// −2 log of its likelihood up to a shared constant (a reprojection χ², plus a track's d²).
  double cost = 0;
};

struct PoseMixture {
  Pose T_G_V = Pose::Identity();
  Matrix6 covariance = Matrix6::Zero();
  /// The weight of the candidates other than the likeliest (0: one candidate carries it all).
  double other_weight = 0;
};

/// The candidates weighed by exp(−cost / 2); the likeliest is the linearization point. Candidates below
/// `min_weight` relative to it are left out. `candidates` is not empty.
PoseMixture mixPoses(const std::vector<PoseCandidate>& candidates, double min_weight = 1e-6);

}  // namespace daisy::localization
