#pragma once
/// One source's (vehicle's) estimate of one target, as daisy/map/targets carries it, and the pose
/// arithmetic of the map (left perturbation in G, vectors ordered (δt, δθ); geometry/pose_estimation.hpp).

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

#include "geometry/camera.hpp"

namespace daisy::mapping {

using geometry::Pose;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

enum class TargetStatus { kUnknown, kSurveyed, kChained, kCalibrated };

/// "unknown", "surveyed", "chained", "calibrated".
const char* toString(TargetStatus status);
/// Inverse of toString; nullopt for anything else.
std::optional<TargetStatus> targetStatusFromString(const std::string& name);

/// A source's published estimate of a target (a record of daisy/map/targets).
struct ExternalEstimate {
  std::uint64_t source_id = 0;
  TargetStatus status = TargetStatus::kUnknown;
  Pose T_G_T = Pose::Identity();
  Matrix6 covariance = Matrix6::Zero();
  int observation_count = 0;
  std::uint64_t revision = 0;
  std::int64_t stamp_ns = 0;
};

/// Finite, and positive definite once symmetrised.
bool positiveDefinite(const Matrix6& M);
/// sqrt of the largest eigenvalue of the symmetrised M (0 if none is positive): the σ along its worst axis.
double largestSigma(const Eigen::Matrix3d& M);

/// z ⊖ T in the left perturbation: (t_z - t_T, log(R_z R_Tᵀ)).
Vector6 poseDifference(const Pose& z, const Pose& T);
/// exp(δ) T: (t + δt, exp([δθ]x) R).
Pose applyPerturbation(const Vector6& delta, const Pose& T);

}  // namespace daisy::mapping
