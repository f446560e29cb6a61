#include "fusion/instant_sync.hpp"

#include <algorithm>

namespace daisy::services::fusion {

using runtime::Disposition;

const char* toString(InputDecision decision) {
  switch (decision) {
    case InputDecision::kAccepted:
    case InputDecision::kRestarted:
      return "accepted";
    case InputDecision::kOtherVehicle:
      return "other_vehicle";
    case InputDecision::kOwnEstimate:
      return "own_estimate";
    case InputDecision::kTargetNotInSite:
      return "target_not_in_site";
    case InputDecision::kNotNewer:
      return "not_newer";
    case InputDecision::kInvalidRecord:
      return "invalid_record";
    case InputDecision::kUnknownCamera:
      return "unknown_camera";
    case InputDecision::kUnknownTarget:
      return "unknown_target";
    case InputDecision::kNonFinite:
      return "non_finite";
    case InputDecision::kZeroStamp:
      return "zero_stamp";
    case InputDecision::kFutureStamp:
      return "future_stamp";
    case InputDecision::kStale:
      return "stale";
    case InputDecision::kDuplicate:
      return "duplicate";
  }
  return "unknown";
}

Disposition dispositionOf(InputDecision decision) {
  switch (decision) {
    case InputDecision::kAccepted:
    case InputDecision::kRestarted:
      return Disposition::kAccepted;
    case InputDecision::kOtherVehicle:
    case InputDecision::kOwnEstimate:
    case InputDecision::kTargetNotInSite:
    case InputDecision::kNotNewer:
      return Disposition::kIgnored;
    default:
      return Disposition::kDropped;
  }
}

InputDecision InstantSynchronizer::checkStamp(std::int64_t stamp_ns, std::int64_t now_ns) {
  if (stamp_ns <= 0) return InputDecision::kZeroStamp;
  if (stamp_ns > now_ns + options_.max_future_ns) return InputDecision::kFutureStamp;
  if (last_estimated_ns_ && stamp_ns <= *last_estimated_ns_ + options_.sync_tolerance_ns) {
    if (*last_estimated_ns_ - stamp_ns > options_.stream_restart_ns) {
      // A restarted simulator: the stream begins again.
      last_estimated_ns_.reset();
      pending_.clear();
      return InputDecision::kRestarted;
    }
    return InputDecision::kStale;
  }
  return InputDecision::kAccepted;
}

PendingInstant& InstantSynchronizer::pendingFor(std::int64_t stamp_ns, std::int64_t now_ns) {
  auto it = pending_.lower_bound(stamp_ns - options_.sync_tolerance_ns);
  if (it != pending_.end() && it->first <= stamp_ns + options_.sync_tolerance_ns) return it->second;
  PendingInstant& p = pending_[stamp_ns];
  p.stamp_ns = stamp_ns;
  p.first_arrival_ns = now_ns;
  return p;
}

InputDecision InstantSynchronizer::addFeatures(localization::FrameObservations features,
                                               std::int64_t now_ns) {
  // Even a stale frame says the camera is back (its feature service restarted): the next instants wait for
  // it again instead of going on without it.
  last_features_ns_[features.camera_id] = now_ns;
  const InputDecision decision = checkStamp(features.stamp_ns, now_ns);
  if (dispositionOf(decision) != Disposition::kAccepted) return decision;
  PendingInstant& p = pendingFor(features.stamp_ns, now_ns);
  const std::uint64_t camera_id = features.camera_id;
  if (!p.features.emplace(camera_id, std::move(features)).second) return InputDecision::kDuplicate;
  return decision;
}

InputDecision InstantSynchronizer::addHomography(localization::StampedHomography homography,
                                                 std::int64_t now_ns) {
  last_homography_ns_ = now_ns;  // as for features: a stale estimate says the service is back
  const InputDecision decision = checkStamp(homography.stamp_ns, now_ns);
  if (dispositionOf(decision) != Disposition::kAccepted) return decision;
  PendingInstant& p = pendingFor(homography.stamp_ns, now_ns);
  const auto key = std::make_pair(homography.camera_id, homography.homography.target_id);
  if (!p.homographies.emplace(key, std::move(homography)).second) return InputDecision::kDuplicate;
  return decision;
}

bool InstantSynchronizer::complete(const PendingInstant& pending, std::int64_t now_ns,
                                   const std::vector<std::uint64_t>& cameras,
                                   const std::function<bool(std::uint64_t)>& is_site_target) const {
  for (const std::uint64_t id : cameras) {
    if (pending.features.count(id)) continue;
    // A camera that delivered nothing for a while (its feature service is down) is not waited for.
    const auto last = last_features_ns_.find(id);
    if (last != last_features_ns_.end() && now_ns - last->second < options_.liveness_ns) return false;
  }
  const bool homographies_alive = last_homography_ns_ && now_ns - *last_homography_ns_ < options_.liveness_ns;
  if (!homographies_alive) return true;
  for (const auto& [camera_id, features] : pending.features) {
    for (const auto& t : features.targets)
      if (is_site_target(t.target_id) && !pending.homographies.count({camera_id, t.target_id})) return false;
  }
  return true;
}

void InstantSynchronizer::markTaken(std::int64_t stamp_ns) {
  last_estimated_ns_ = std::max(last_estimated_ns_.value_or(stamp_ns), stamp_ns);
}

std::vector<PendingInstant> InstantSynchronizer::takeReady(
    std::int64_t now_ns, const std::vector<std::uint64_t>& cameras,
    const std::function<bool(std::uint64_t)>& is_site_target) {
  std::vector<PendingInstant> ready;
  std::optional<std::int64_t> ready_until;
  for (const auto& [stamp, pending] : pending_) {
    if (complete(pending, now_ns, cameras, is_site_target) ||
        now_ns >= pending.first_arrival_ns + options_.wait_timeout_ns)
      ready_until = stamp;
  }
  if (!ready_until) return ready;
  while (!pending_.empty() && pending_.begin()->first <= *ready_until) {
    ready.push_back(std::move(pending_.begin()->second));
    pending_.erase(pending_.begin());
    markTaken(ready.back().stamp_ns);
  }
  return ready;
}

std::vector<PendingInstant> InstantSynchronizer::takeAll() {
  std::vector<PendingInstant> all;
  while (!pending_.empty()) {
    all.push_back(std::move(pending_.begin()->second));
    pending_.erase(pending_.begin());
    markTaken(all.back().stamp_ns);
  }
  return all;
}

std::optional<std::int64_t> InstantSynchronizer::nextDeadline() const {
  std::optional<std::int64_t> deadline;
  for (const auto& [stamp, pending] : pending_) {
    (void)stamp;
    const std::int64_t d = pending.first_arrival_ns + options_.wait_timeout_ns;
    if (!deadline || d < *deadline) deadline = d;
  }
  return deadline;
}

}  // namespace daisy::services::fusion
