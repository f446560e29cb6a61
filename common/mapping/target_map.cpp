#include "mapping/target_map.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "geometry/target_corners.hpp"
#include "geometry/rotation.hpp"

namespace daisy::mapping {
namespace {

bool finitePose(const Pose& T) { return T.matrix().allFinite(); }

}  // namespace

const char* toString(ObserveResult result) {
  switch (result) {
    case ObserveResult::kFused: return "fused";
    case ObserveResult::kUnknownTarget: return "unknown_target";
    case ObserveResult::kSurveyed: return "surveyed";
    case ObserveResult::kDepthRejected: return "depth_rejected";
    case ObserveResult::kNonFinite: return "non_finite";
    case ObserveResult::kOutlier: return "outlier";
    case ObserveResult::kOptimised: return "optimised";
  }
  return "?";
}

std::array<Eigen::Vector3d, 4> targetCorners(const TargetInfo& info) {
  return geometry::targetCorners(info.width_m, info.height_m);
}

double MapEntry::positionSigma() const { return largestSigma(covariance.topLeftCorner<3, 3>()); }
double MapEntry::rotationSigma() const { return largestSigma(covariance.bottomRightCorner<3, 3>()); }

void TargetMap::addTarget(const TargetInfo& info) {
  auto it = entries_.find(info.target_id);
  if (it != entries_.end()) {
    it->second.info = info;
    return;
  }
  MapEntry entry;
  entry.info = info;
  entries_.emplace(info.target_id, entry);
}

void TargetMap::addSurveyed(const TargetInfo& info, const Pose& T_G_T) {
  MapEntry& entry = entries_[info.target_id];
  entry.info = info;
  entry.status = TargetStatus::kSurveyed;
  entry.T_G_T = T_G_T;
  entry.covariance.setZero();
  entry.information.setZero();
  entry.common_covariance.setZero();
  entry.depth = 0;
  ++entry.revision;
  ++revision_;
}

const MapEntry* TargetMap::find(std::uint64_t target_id) const {
  const auto it = entries_.find(target_id);
  return it == entries_.end() ? nullptr : &it->second;
}

bool TargetMap::accepts(std::uint64_t target_id, int localizer_depth) const {
  const MapEntry* entry = find(target_id);
  return entry && entry->status != TargetStatus::kSurveyed && localizer_depth < entry->depth;
}

void TargetMap::updateReportedCovariance(MapEntry& entry) const {
  const Matrix6 info_cov = entry.information.inverse();
  entry.covariance = 0.5 * (info_cov + info_cov.transpose()) + entry.common_covariance;
}

void TargetMap::promote(MapEntry& entry) const {
  if (entry.status == TargetStatus::kUnknown) entry.status = TargetStatus::kChained;
  if (entry.status == TargetStatus::kChained && entry.observation_count >= rule_.min_observations &&
      entry.positionSigma() <= rule_.max_position_sigma_m && entry.rotationSigma() <= rule_.max_rotation_sigma_rad) {
    entry.status = TargetStatus::kCalibrated;
  }
}

ObserveResult TargetMap::observe(std::uint64_t target_id, const TargetObservation& observation) {
  auto it = entries_.find(target_id);
  if (it == entries_.end()) return ObserveResult::kUnknownTarget;
  MapEntry& entry = it->second;
  if (entry.status == TargetStatus::kSurveyed) return ObserveResult::kSurveyed;
  if (!finitePose(observation.T_G_T) || !positiveDefinite(observation.covariance) ||
      !observation.common_covariance.allFinite()) {
    return ObserveResult::kNonFinite;
  }
  if (observation.localizer_depth >= entry.depth) return ObserveResult::kDepthRejected;
  if (entry.optimised) return ObserveResult::kOptimised;

  const Matrix6 observation_information = observation.covariance.inverse();
  if (entry.observation_count == 0) {
    entry.T_G_T = observation.T_G_T;
    entry.information = observation_information;
    entry.common_covariance = observation.common_covariance;
  } else {
    const Vector6 innovation = poseDifference(observation.T_G_T, entry.T_G_T);
    if (entry.observation_count >= rule_.min_observations) {
      const Matrix6 S = entry.covariance + observation.covariance;
      const double chi2 = innovation.dot(S.ldlt().solve(innovation));
      if (!(chi2 <= rule_.outlier_chi2)) return ObserveResult::kOutlier;
    }
    const Matrix6 information = entry.information + observation_information;
    const Vector6 step = information.ldlt().solve(observation_information * innovation);
    entry.T_G_T = applyPerturbation(step, entry.T_G_T);
    entry.information = 0.5 * (information + information.transpose());
    if (observation.common_covariance.trace() < entry.common_covariance.trace()) {
      entry.common_covariance = observation.common_covariance;
    }
  }
  ++entry.observation_count;
  entry.depth = std::min(entry.depth, observation.localizer_depth + 1);
  entry.stamp_ns = std::max(entry.stamp_ns, observation.stamp_ns);
  updateReportedCovariance(entry);
  promote(entry);
  ++entry.revision;
  ++revision_;
  return ObserveResult::kFused;
}

RecordResult TargetMap::mergeExternal(std::uint64_t target_id, const ExternalEstimate& estimate) {
  if (!find(target_id)) return RecordResult::kInvalid;
  return fleet_.insert(target_id, estimate);
}

std::optional<Localizer> TargetMap::localizer(std::uint64_t target_id) const {
  const MapEntry* entry = find(target_id);
  if (!entry) return std::nullopt;
  if (entry->localizes()) return Localizer{entry->T_G_T, entry->covariance, entry->depth, false};
  const FusedTarget* fused = fleet_.find(target_id);
  if (!fused || !fused->localizes()) return std::nullopt;
  // The depth of the fleet's estimate is unknown here: deeper than anything of this vehicle's own chain,
  // so none of this vehicle's own targets is re-estimated from it.
  return Localizer{fused->T_G_T, fused->covariance, MapEntry::kNoDepth / 2, true};
}

bool TargetMap::adoptOptimised(std::uint64_t target_id, const Pose& T_G_T, const Matrix6& covariance) {
  auto it = entries_.find(target_id);
  if (it == entries_.end() || it->second.status == TargetStatus::kSurveyed || it->second.observation_count == 0 ||
      !finitePose(T_G_T) || !positiveDefinite(covariance))
    return false;
  MapEntry& entry = it->second;
  const Matrix6 half = 0.25 * (covariance + covariance.transpose());
  entry.T_G_T = T_G_T;
  entry.information = half.inverse();
  entry.common_covariance = half;
  updateReportedCovariance(entry);
  promote(entry);
  entry.optimised = entry.status == TargetStatus::kCalibrated;
  ++entry.revision;
  ++revision_;
  return true;
}

void TargetMap::adoptEstimates(const TargetMap& other) {
  for (const auto& [id, loaded] : other.entries_) {
    auto it = entries_.find(id);
    if (it == entries_.end() || it->second.status == TargetStatus::kSurveyed) continue;
    if (loaded.status == TargetStatus::kSurveyed) continue;
    MapEntry entry = loaded;
    entry.info = it->second.info;
    // A new revision: the pose came back through the file (a quaternion, in decimal), so its bits may
    // differ from the record published before. At the same revision the fleet's maps would tell the two
    // apart by content, and this robot, never seeing its old record again, would hold another one.
    ++entry.revision;
    it->second = entry;
    ++revision_;
  }
}

void TargetMap::restoreEntry(const MapEntry& entry) {
  entries_[entry.info.target_id] = entry;
  ++revision_;
}

}  // namespace daisy::mapping
