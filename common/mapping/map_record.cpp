#include "mapping/map_record.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "geometry/rotation.hpp"

namespace daisy::mapping {

const char* toString(TargetStatus status) {
  switch (status) {
    case TargetStatus::kUnknown: return "unknown";
    case TargetStatus::kSurveyed: return "surveyed";
    case TargetStatus::kChained: return "chained";
    case TargetStatus::kCalibrated: return "calibrated";
  }
  return "unknown";
}

std::optional<TargetStatus> targetStatusFromString(const std::string& name) {
  for (auto s : {TargetStatus::kUnknown, TargetStatus::kSurveyed, TargetStatus::kChained, TargetStatus::kCalibrated}) {
    if (name == toString(s)) return s;
  }
  return std::nullopt;
}

bool positiveDefinite(const Matrix6& M) {
  if (!M.allFinite()) return false;
  const Eigen::LLT<Matrix6> llt(0.5 * (M + M.transpose()));
  return llt.info() == Eigen::Success;
}

double largestSigma(const Eigen::Matrix3d& M) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(0.5 * (M + M.transpose()), Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, solver.eigenvalues().maxCoeff()));
}

Vector6 poseDifference(const Pose& z, const Pose& T) {
  Vector6 d;
  d.head<3>() = z.translation() - T.translation();
  d.tail<3>() = geometry::logSO3(z.linear() * T.linear().transpose());
  return d;
}

Pose applyPerturbation(const Vector6& delta, const Pose& T) {
  Pose out = Pose::Identity();
  out.linear() = geometry::nearestRotation(geometry::expSO3(delta.tail<3>()) * T.linear());
  out.translation() = T.translation() + delta.head<3>();
  return out;
}

}  // namespace daisy::mapping
