#pragma once
/// The homography service's logic, without DDS: per frame of one vehicle's cameras and per site target
/// seen, localization::estimateTargetHomography (the greenhouse paper's G_plane, G, H, every decomposition
/// candidate and the chosen one, cases II and III; common/localization/target_homography.hpp), against the
/// target's pose from the site or from daisy/map/targets.
///
/// Not thread-safe: one caller at a time (the node serializes).

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "localization/camera_intake.hpp"
#include "localization/site.hpp"
#include "localization/target_homography.hpp"
#include "localization/target_view.hpp"
#include "mapping/target_map.hpp"
#include "runtime/decision.hpp"

namespace daisy::services::homography {

using geometry::Pose;

struct HomographyCoreOptions {
  /// Frames of other vehicles are ignored.
  std::uint64_t vehicle_id = 0;
  /// Ground vehicle: the planar constraint takes part in the choice of candidate.
  bool ground_vehicle = true;
  /// d*: distance of the reference camera to the target plane (m), > 0.
  double reference_distance_m = 2.0;
  /// A frame older than (or as old as) its camera's last one is dropped (e.g. a stale frame), unless the
  /// camera's stream restarted (a simulator restarted on a fixed epoch, or one that ran ahead of the
  /// clock): the frame is at least `restart_back_ns` older than the last one and either within
  /// `restart_window_ns` of the wall clock `now_ns` given to processFrame, or only older frames came for
  /// `restart_after_ns` of wall-clock time. Without a clock (now_ns = 0), never.
  std::int64_t restart_back_ns = 1'000'000'000;
  std::int64_t restart_window_ns = 2'000'000'000;
  std::int64_t restart_after_ns = 3'000'000'000;
};

/// The options for vehicle `vehicle_name` of `site` (its id and kind). Throws std::invalid_argument
/// naming the vehicle when the site has no such vehicle.
HomographyCoreOptions coreOptionsFor(const scenario::Scenario& site, const std::string& vehicle_name,
                                     double reference_distance_m);

/// What processFrame did with a frame.
enum class FrameDecision {
  kProcessed,  ///< its targets were estimated ("processed.frames")
  kRestarted,  ///< processed as the first frame of a restarted camera stream
  kOtherVehicle,
  kUnknownCamera,    ///< no usable calibration of its camera yet
  kDuplicateFrame,   ///< the same stamp as the camera's last frame
  kOutOfOrderFrame,  ///< older than the camera's last frame
};
const char* toString(FrameDecision decision);
runtime::Disposition dispositionOf(FrameDecision decision);

/// Why a target of a processed frame got no estimate.
enum class TargetDecision {
  kUnknownTarget,    ///< not a target of the site
  kDuplicateTarget,  ///< seen twice in the frame: the first counts
};
const char* toString(TargetDecision decision);
runtime::Disposition dispositionOf(TargetDecision decision);

/// What setTarget did with a map record.
enum class MapRecordDecision {
  kAccepted,
  kUnknownTarget,  ///< not a target of the site
  kNotNewer,       ///< an older (or the same) revision of what this source already sent
};
const char* toString(MapRecordDecision decision);
runtime::Disposition dispositionOf(MapRecordDecision decision);

struct FrameResult {
  FrameDecision decision = FrameDecision::kProcessed;
  /// One per distinct site target of a processed frame, in the frame's order.
  std::vector<localization::StampedHomography> estimates;
  /// The targets of a processed frame that got none.
  std::vector<TargetDecision> skipped;
};

/// The heartbeat counters of a frame's result, each derived from its enums: the frame's decision
/// ("processed.frames", "restarted.camera_stream", "dropped.out_of_order_frame", ...), each skipped
/// target's ("dropped.unknown_target") and each estimate's choice ("estimates.chosen", ...).
std::vector<runtime::CountedEvent> countedEvents(const FrameResult& result);

class HomographyCore {
 public:
  /// Throws std::invalid_argument for a d* that is not a finite number > 0, or two site targets with one id.
  HomographyCore(const HomographyCoreOptions& options, std::vector<localization::SiteTarget> site);

  /// Intrinsics and mounting of one camera (localization::checkCamera). Replaces an earlier one.
  localization::CameraDecision setCamera(const localization::CameraCalibration& calibration);
  /// One source's estimate of one target (daisy/map/targets). Per source the newest revision counts;
  /// the target is calibrated when a source's newest estimate has status surveyed or calibrated:
  /// a surveyed estimate is preferred to a calibrated one, then the most recent stamp. A site's
  /// surveyed pose counts as surveyed and is overridden only by a surveyed map estimate.
  MapRecordDecision setTarget(std::uint64_t target_id, const mapping::ExternalEstimate& estimate);

  /// The homographies of every site target seen in `frame`. `now_ns`: the wall clock (CLOCK_REALTIME, what
  /// stamps are in) for the restart rule; 0 for none.
  FrameResult processFrame(const localization::FrameObservations& frame, std::int64_t now_ns = 0);

  /// T_G_T of a calibrated target, nullopt when it is not calibrated (or not in the site).
  std::optional<Pose> calibratedPose(std::uint64_t target_id) const;
  const HomographyCoreOptions& options() const { return options_; }

 private:
  struct TargetState {
    localization::SiteTarget site;
    std::map<std::uint64_t, mapping::ExternalEstimate> sources;  ///< by source_id
    std::optional<Pose> T_G_T;                                   ///< the pose in use, if calibrated
  };
  struct Stream {
    std::int64_t last_stamp_ns = 0;
    std::int64_t first_rejected_now_ns = 0;  ///< wall clock of the first drop since the last accepted frame
  };

  void chooseCalibration(TargetState& target);
  FrameDecision admitFrame(const localization::FrameObservations& frame, std::int64_t now_ns);

  HomographyCoreOptions options_;
  std::map<std::uint64_t, TargetState> targets_;              ///< by target_id
  std::map<std::uint64_t, localization::RigCamera> cameras_;  ///< by camera_id
  std::map<std::uint64_t, Stream> streams_;                   ///< by camera_id
};

}  // namespace daisy::services::homography
