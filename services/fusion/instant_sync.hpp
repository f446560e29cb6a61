#pragma once
/// The fusion service's synchronisation, without DDS: it gathers the pieces of one instant of one
/// vehicle, the FrameObservations of every camera with the same stamp (within `sync_tolerance_ns`) and the
/// homographies of the site targets in them, and says when an instant is ready: when it is complete or
/// `wait_timeout_ns` after its first piece arrived, whichever is first (never later: the homography service
/// may be dead, and then the rig estimator runs from the features alone); older pending instants go
/// first. A camera that delivered no features for `liveness_ns`, or a homography service that delivered
/// nothing for as long, is not waited for. Pieces at or before the newest estimated instant are stale;
/// pieces more than `stream_restart_ns` before it restart the stream (a restarted simulator).

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "localization/target_homography.hpp"
#include "localization/target_view.hpp"
#include "runtime/decision.hpp"

namespace daisy::services::fusion {

struct SyncOptions {
  std::int64_t wait_timeout_ns = 20'000'000;
  std::int64_t sync_tolerance_ns = 1'000'000;
  /// Pieces stamped further than this in the future of `now` are dropped.
  std::int64_t max_future_ns = 2'000'000'000;
  std::int64_t stream_restart_ns = 5'000'000'000;
  std::int64_t liveness_ns = 1'000'000'000;
};

/// What the fusion service did with one input sample.
enum class InputDecision {
  kAccepted,
  kRestarted,        ///< accepted as the first piece of a restarted stream (pending instants dropped)
  kOtherVehicle,     ///< another vehicle's (ignored)
  kOwnEstimate,      ///< a map record this service published (ignored)
  kTargetNotInSite,  ///< a map record of a target the site does not have (ignored)
  kNotNewer,         ///< a map record older than the one held (ignored)
  kInvalidRecord,    ///< a map record with a non-finite pose or a covariance that is not positive definite
  kUnknownCamera,    ///< no usable calibration of the camera yet
  kUnknownTarget,    ///< a homography of a target the site does not have
  kNonFinite,        ///< NaN or infinity in the corners or their covariances
  kZeroStamp,
  kFutureStamp,
  kStale,      ///< at or before the newest estimated instant
  kDuplicate,  ///< this instant has that camera's (or camera and target's) piece already
};
const char* toString(InputDecision decision);
runtime::Disposition dispositionOf(InputDecision decision);

/// The pieces of one instant.
struct PendingInstant {
  std::int64_t stamp_ns = 0;
  std::int64_t first_arrival_ns = 0;
  std::map<std::uint64_t, localization::FrameObservations> features;  ///< by camera
  std::map<std::pair<std::uint64_t, std::uint64_t>, localization::StampedHomography>
      homographies;  ///< (camera, target)
};

class InstantSynchronizer {
 public:
  explicit InstantSynchronizer(SyncOptions options) : options_(options) {}

  /// Files a camera's frame (its vehicle and camera already checked).
  InputDecision addFeatures(localization::FrameObservations features, std::int64_t now_ns);
  /// Files a homography (its vehicle, camera and target already checked).
  InputDecision addHomography(localization::StampedHomography homography, std::int64_t now_ns);

  /// Every instant ready at `now_ns`, oldest first, removed from the pending ones. `cameras`: the ids of
  /// the vehicle's known cameras; `is_site_target`: whether a homography of a target is to be waited for.
  std::vector<PendingInstant> takeReady(std::int64_t now_ns, const std::vector<std::uint64_t>& cameras,
                                        const std::function<bool(std::uint64_t)>& is_site_target);
  /// Every pending instant now (end of a run).
  std::vector<PendingInstant> takeAll();
  /// When takeReady() next has something to do without new input, or nullopt when nothing is pending.
  std::optional<std::int64_t> nextDeadline() const;

 private:
  InputDecision checkStamp(std::int64_t stamp_ns, std::int64_t now_ns);
  PendingInstant& pendingFor(std::int64_t stamp_ns, std::int64_t now_ns);
  bool complete(const PendingInstant& pending, std::int64_t now_ns, const std::vector<std::uint64_t>& cameras,
                const std::function<bool(std::uint64_t)>& is_site_target) const;
  void markTaken(std::int64_t stamp_ns);

  SyncOptions options_;
  std::map<std::int64_t, PendingInstant> pending_;  ///< by stamp
  std::optional<std::int64_t> last_estimated_ns_;
  std::map<std::uint64_t, std::int64_t> last_features_ns_;  ///< arrival time by camera
  std::optional<std::int64_t> last_homography_ns_;
};

}  // namespace daisy::services::fusion
