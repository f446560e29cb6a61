#include "mapping/map_record.hpp"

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
