#pragma once
/// The fusion service's logic, without DDS: per instant (vehicle, stamp) of one vehicle
/// (instant_sync.hpp), the vehicle pose from the targets its cameras see by the greenhouse paper's seed
/// method (localization/seed_estimator.hpp, cases II and III) and by daisy's rig estimator
/// (localization/rig_estimator.hpp), and the daisy-chaining of new targets into the vehicle's target map
/// (localization/target_chaining.hpp, case IV; mapping/target_map.hpp).
///
/// Every primary pose is checked against the vehicle's track (localization/pose_track.hpp): an outlier
/// ("track.outlier") goes out as no measured pose, primary or the estimators' own, and chains no target.
/// The other estimator's own stream has a track of its own: its outliers ("track.<rig|seed>.outlier") are
/// not published either.
/// An instant with no pose (no target in view, none that localizes, no estimate, an outlier) publishes
/// the track's coasted pose as the primary, marked coasted, for at most TrackOptions::max_coast_ns after
/// the last measured one ("coasted.poses"), up to TrackOptions::max_odometry_coast_ns on the vehicle's
/// wheel odometry (onOdometry); it chains nothing. The first measured pose after a coast
/// reports how far the coast was off ("coasted.recoveries", InstantResult::recovery).
///
/// Primary: the selected estimator's pose; when the seed method is selected and has none at an instant
/// (no homographies), the rig's, counted as "fallback.primary_from_rig", so poses keep coming while the
/// homography service restarts. The seed method never stands in for the rig: the rig fails or is unsure
/// only when the instant's corners or targets are suspect, and so is the seed method's pose from them. The rig estimator starts from the previous pose (when at
/// most `previous_pose_max_age_ns` old), else the seed pose, else a plane pose.
///
/// Not thread-safe: the node serializes calls.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "fusion/instant_sync.hpp"
#include "localization/camera_intake.hpp"
#include "localization/loop_closure.hpp"
#include "localization/pose_track.hpp"
#include "localization/site.hpp"
#include "localization/target_chaining.hpp"
#include "localization/vehicle_estimate.hpp"
#include "mapping/target_map.hpp"

namespace daisy::services::fusion {

using geometry::Pose;
using localization::Estimator;
using localization::VehicleEstimate;
using mapping::Matrix6;

struct FusionOptions {
  std::string vehicle_name;
  std::uint64_t vehicle_id = 0;
  /// kFull6Dof for air vehicles, kPlanar3Dof for ground ones.
  bool air_vehicle = false;
  Estimator primary = Estimator::kRig;
  /// Source ids of the published poses: primary, rig and seed (runtime::stableId("fusion/<vehicle>"),
  /// "fusion/<vehicle>/rig", "fusion/<vehicle>/seed").
  std::uint64_t source_id = 0;
  std::uint64_t rig_source_id = 0;
  std::uint64_t seed_source_id = 0;
  /// d* when a homography does not carry it (m).
  double reference_distance_m = 2.0;
  SyncOptions sync;
  std::int64_t previous_pose_max_age_ns = 500'000'000;
  double max_rms_px = 2.0;
  /// Target observations with a larger reprojection RMS are not fused.
  double max_target_rms_px = 2.0;
  /// An estimate whose own covariance puts its position σ (√ trace of the position block) above this is
  /// not published ("skipped.uncertain_<rig|seed>"): the seed method's poses are good to 6 mm (median σ
  /// over the aisle), 16 mm (99th percentile), but from one target at the edge of the view they claim
  /// σ ≈ 1 m and were up to 53 cm off. No pose is to go out more than 10 cm off: at 3 cm that is more
  /// than 3σ (generated aisles, generated_scenarios_test: the seed method's poses at σ 4-10 cm were
  /// 8-16 cm off).
  double max_position_sigma_m = 0.03;
  mapping::PromotionRule promotion;
  /// The track the primary pose is checked against (its `planar` follows air_vehicle).
  localization::TrackOptions track;
  /// The pose graph optimised when the chain closes a loop (localization/loop_closure.hpp).
  localization::LoopClosureOptions loop_closure;
};

/// The options for vehicle `vehicle_name` of `site`. Throws std::invalid_argument naming the vehicle
/// when the site has no such vehicle.
FusionOptions fusionOptionsFor(const scenario::Scenario& site, const std::string& vehicle_name,
                               Estimator primary);

/// What an instant's estimation met, for the heartbeat (toString is the whole counter name).
enum class InstantEvent {
  kProcessedInstant,           ///< "processed.instants"
  kProcessedPose,              ///< "processed.poses"
  kSkippedNoTarget,            ///< "skipped.no_target"
  kSkippedNoLocalizingTarget,  ///< "skipped.no_localizing_target"
  kSkippedNoEstimate,          ///< "skipped.no_estimate"
  kUnknownTarget,              ///< "dropped.unknown_target": a seen target the site does not have
  kRigFailed,                  ///< "dropped.rig_failed"
  kPrimaryFromRig,             ///< "fallback.primary_from_rig"
  kUncertainRig,               ///< "skipped.uncertain_rig": its σ above max_position_sigma_m
  kUncertainSeed,              ///< "skipped.uncertain_seed"
  /// "skipped.disagreeing_<rig|seed>": the estimator that is not the primary disagrees with it beyond
  /// χ² 99.9% of their summed covariances (localization::disagreement); its pose does not go out.
  kDisagreeingRig,
  kDisagreeingSeed,
  kCoastedPose,                ///< "coasted.poses": the primary pose of this instant is the track's coast
  kRecovered,                  ///< "coasted.recoveries": a measured pose again after coasted ones
};
const char* toString(InstantEvent event);

/// The estimator that is not `primary`: its poses go out on their own stream.
inline Estimator otherEstimator(Estimator primary) {
  return primary == Estimator::kRig ? Estimator::kSeed : Estimator::kRig;
}

/// The heartbeat counter of a track's decision: "track.<decision>" for the primary's track,
/// "track.<rig|seed>.<decision>" for the track of that estimator's own stream.
std::string trackCounter(localization::TrackDecision decision, std::optional<Estimator> own_stream = std::nullopt);

/// A pose to publish.
struct PublishedPose {
  std::uint64_t source_id = 0;
  VehicleEstimate estimate;
};

/// What one instant produced.
struct InstantResult {
  std::int64_t stamp_ns = 0;
  /// The primary (source_id) and the estimators' own (rig_source_id, seed_source_id).
  std::vector<PublishedPose> poses;
  std::optional<VehicleEstimate> rig;
  std::optional<VehicleEstimate> seed;
  /// Which estimator produced the primary pose.
  std::optional<Estimator> primary_from;
  /// What the track made of the primary pose (an outlier is not in `poses`).
  std::optional<localization::TrackCheck> track;
  /// The first measured pose after coasted ones: how long the coast was and how far off (the track's
  /// since_fix_ns and correction).
  std::optional<localization::TrackCheck> recovery;
  /// Targets whose map entry changed.
  std::vector<std::uint64_t> changed_targets;
  /// A loop closed at this instant: what the pose graph did (its targets are in changed_targets).
  std::optional<localization::LoopClosure> loop_closure;
  /// Heartbeat counters to add 1 to, each derived from an event enum (InstantEvent, SeedEvent,
  /// ChainEvent, TrackDecision, mapping::ObserveResult).
  std::vector<std::string> counters;
  int cameras = 0;
  int homographies = 0;
};

class FusionCore {
 public:
  /// `map` holds this vehicle's earlier estimates (from --map-file) or is empty; the site's targets are
  /// added to it, its surveyed ones with the site's pose.
  FusionCore(FusionOptions options, const std::vector<localization::SiteTarget>& site,
             mapping::TargetMap map = mapping::TargetMap());

  localization::CameraDecision onCameraInfo(const localization::CameraCalibration& calibration);
  InputDecision onFeatures(localization::FrameObservations features, std::int64_t now_ns);
  InputDecision onHomography(localization::StampedHomography homography, std::int64_t now_ns);
  /// Another source's estimate of target `target_id` (daisy/map/targets), a record of the fleet's fused
  /// map; this core's own come through recordPublished and are ignored here.
  InputDecision onMapTarget(std::uint64_t target_id, const mapping::ExternalEstimate& estimate);
  /// This core's own estimate as it was published on daisy/map/targets: the fused map holds it as every
  /// other robot does, so the same records give the same fused map everywhere.
  void recordPublished(std::uint64_t target_id, const mapping::ExternalEstimate& estimate);
  /// A wheel odometry sample of vehicle `vehicle_id` (daisy/vehicle/odometry): the tracks predict and
  /// coast on it (localization/pose_track.hpp). kStale when not newer than the last one.
  InputDecision onOdometry(std::uint64_t vehicle_id, const localization::OdometrySample& sample);

  /// Estimates every instant that is ready at `now_ns` (complete, timed out, or older than a ready one).
  std::vector<InstantResult> poll(std::int64_t now_ns);
  /// Estimates every pending instant now, then closes a pending loop whatever the interval (end of a
  /// run; the closure comes in a result of its own, at the last instant's stamp).
  std::vector<InstantResult> flush();
  /// When poll() next has something to do without new input (ns), or nullopt when nothing is pending.
  std::optional<std::int64_t> nextDeadline() const { return sync_.nextDeadline(); }

  const mapping::TargetMap& map() const { return map_; }
  const FusionOptions& options() const { return options_; }

 private:
  InstantResult estimate(const PendingInstant& pending);
  /// The instant's measured poses and chaining (none when the track calls the primary an outlier).
  InstantResult estimateMeasured(const PendingInstant& pending);
  /// Publishes the track's coasted pose in `result` when there is one.
  void coast(InstantResult& result) const;
  /// Records a loop closure in `result` (changed targets, counters).
  static void addLoopClosure(InstantResult& result, localization::LoopClosure closure);
  std::optional<VehicleEstimate> estimateWith(Estimator estimator,
                                              const std::vector<const localization::Sighting*>& use,
                                              const std::optional<Pose>& start, InstantResult* result) const;

  FusionOptions options_;
  mapping::TargetMap map_;
  InstantSynchronizer sync_;
  std::map<std::uint64_t, localization::RigCamera> cameras_;
  std::optional<std::pair<std::int64_t, Pose>> previous_pose_;
  localization::PoseTrack track_;
  /// The track of the estimator that is not the primary, for its own stream.
  localization::PoseTrack other_track_;
  /// Coasted poses went out since the last measured one.
  bool coasting_ = false;
  localization::LoopCloser loop_;
  std::int64_t last_stamp_ns_ = 0;
};

}  // namespace daisy::services::fusion
