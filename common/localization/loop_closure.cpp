#include "localization/loop_closure.hpp"

#include <algorithm>

#include "geometry/rotation.hpp"

namespace daisy::localization {
namespace {

bool ownEstimate(const mapping::MapEntry& entry) {
  return entry.status != mapping::TargetStatus::kSurveyed && entry.status != mapping::TargetStatus::kUnknown &&
         entry.observation_count > 0;
}

/// Another source's calibrated (or surveyed) record of the target, the best by trace outside conflicts.
std::optional<mapping::GraphTarget::Prior> fleetPrior(const mapping::TargetMap& map, std::uint64_t target_id,
                                                     std::uint64_t own_source_id) {
  const auto* records = map.fleet().records(target_id);
  const mapping::FusedTarget* fused = map.fleet().find(target_id);
  if (!records || !fused) return std::nullopt;
  std::optional<mapping::GraphTarget::Prior> best;
  for (const auto& [source, role] : fused->roles) {
    if (source == own_source_id || role == mapping::RecordRole::kConflict) continue;
    const auto it = records->find(source);
    if (it == records->end()) continue;
    const mapping::ExternalEstimate& record = it->second.estimate;
    if (record.status != mapping::TargetStatus::kCalibrated) continue;
    if (!best || record.covariance.trace() < best->covariance.trace())
      best = mapping::GraphTarget::Prior{record.T_G_T, record.covariance};
  }
  return best;
}

}  // namespace

LoopCloser::LoopCloser(LoopClosureOptions options, bool planar, std::uint64_t own_source_id)
    : options_(options), own_source_id_(own_source_id), graph_([planar] {
        mapping::GraphOptions graph;
        graph.planar = planar;
        return graph;
      }()) {}

void LoopCloser::addInstant(const mapping::TargetMap& map, const std::vector<Sighting>& sightings,
                            const VehicleEstimate& vehicle, std::int64_t stamp_ns) {
  if (!options_.enabled) return;
  std::set<std::uint64_t> targets;
  for (const Sighting& s : sightings)
    if (map.find(s.view.target_id)) targets.insert(s.view.target_id);
  if (targets.empty()) return;
  bool due = !last_keyframe_pose_;
  if (!due) {
    const Pose& last = *last_keyframe_pose_;
    due = (vehicle.T_G_V.translation() - last.translation()).norm() >= options_.keyframe_distance_m ||
          geometry::rotationAngle(vehicle.T_G_V.linear() * last.linear().transpose()) >= options_.keyframe_angle_rad ||
          !std::includes(last_keyframe_targets_.begin(), last_keyframe_targets_.end(), targets.begin(), targets.end());
  }
  if (!due) return;

  // Only a keyframe copies its sightings' corners.
  mapping::Keyframe keyframe;
  keyframe.stamp_ns = stamp_ns;
  keyframe.T_G_V = vehicle.T_G_V;
  for (const Sighting& s : sightings) {
    if (!targets.count(s.view.target_id)) continue;
    mapping::GraphSighting g;
    g.target_id = s.view.target_id;
    g.camera = {s.camera->K, s.camera->T_V_C};
    g.corners_T = s.corners_T;
    g.pixels_px = s.view.corners_px;
    g.covariances_px2 = s.view.covariances_px2;
    keyframe.sightings.push_back(g);
  }
  for (const std::uint64_t id : targets) {
    const auto it = last_seen_at_.find(id);
    if (it == last_seen_at_.end()) {
      ++targets_seen_;
      continue;
    }
    if (targets_seen_ - it->second >= options_.loop_min_new_targets && trigger_.empty()) trigger_ = "revisit";
  }
  for (const std::uint64_t id : targets) last_seen_at_[id] = targets_seen_;
  last_keyframe_pose_ = vehicle.T_G_V;
  last_keyframe_targets_ = targets;
  graph_.addKeyframe(std::move(keyframe));
  if (graph_.keyframes().size() > options_.max_keyframes) thin();
}

void LoopCloser::noteFleetRecord(const mapping::TargetMap& map, std::uint64_t target_id, std::uint64_t source_id) {
  if (!options_.enabled || source_id == own_source_id_) return;
  const mapping::MapEntry* entry = map.find(target_id);
  if (!entry || !ownEstimate(*entry)) return;
  if (fleet_records_seen_.insert({source_id, target_id}).second && trigger_.empty()) trigger_ = "fleet";
}

std::optional<LoopClosure> LoopCloser::closeIfDue(mapping::TargetMap& map, std::int64_t stamp_ns) {
  if (!pending()) return std::nullopt;
  if (last_closed_ns_ && stamp_ns - *last_closed_ns_ < options_.min_interval_ns) return std::nullopt;
  last_closed_ns_ = stamp_ns;
  return close(map);
}

std::optional<LoopClosure> LoopCloser::closeNow(mapping::TargetMap& map) {
  if (!pending()) return std::nullopt;
  return close(map);
}

LoopClosure LoopCloser::close(mapping::TargetMap& map) {
  LoopClosure closure;
  closure.trigger = trigger_;
  trigger_.clear();
  std::map<std::uint64_t, mapping::GraphTarget> targets;
  std::set<std::uint64_t> own;
  for (const auto& [id, entry] : map.entries()) {
    mapping::GraphTarget target;
    if (entry.status == mapping::TargetStatus::kSurveyed) {
      target.T_G_T = entry.T_G_T;
      target.fixed = true;
    } else if (ownEstimate(entry)) {
      target.T_G_T = entry.T_G_T;
      target.prior = fleetPrior(map, id, own_source_id_);
      own.insert(id);
    } else if (const auto localizer = map.localizer(id); localizer && localizer->from_fleet) {
      target.T_G_T = localizer->T_G_T;
      target.prior = mapping::GraphTarget::Prior{localizer->T_G_T, localizer->covariance};
    } else {
      continue;
    }
    targets.emplace(id, target);
  }
  closure.graph = graph_.optimise(targets);
  if (!closure.graph.ok) {
    closure.rejected = true;
    return closure;
  }
  // A target with no sighting in the graph only took its prior: another robot's estimate is not this
  // robot's.
  for (const auto& [id, optimised] : closure.graph.targets)
    if (own.count(id) && optimised.sightings > 0 && map.adoptOptimised(id, optimised.T_G_T, optimised.covariance))
      closure.changed_targets.push_back(id);
  return closure;
}

void LoopCloser::thin() {
  const std::vector<mapping::Keyframe>& all = graph_.keyframes();
  mapping::PoseGraph thinned(graph_.options());
  const std::size_t half = all.size() / 2;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (i >= half || i % 2 == 0) thinned.addKeyframe(all[i]);
  graph_ = std::move(thinned);
}

}  // namespace daisy::localization
