#pragma once
/// The fusion service's logic, without DDS: per instant (vehicle, stamp) of one vehicle, the vehicle
/// pose from the targets its cameras see, by the greenhouse paper's seed method (cases II/III, and
/// case IV for new targets; seeds/000 section 3) and by daisy's rig estimator (every corner of every
/// localizing target seen by every camera at that instant), and the daisy-chaining of new targets into
/// the vehicle's target map (common/mapping/target_map.hpp).
///
/// Instants: the pieces of one instant are the FrameFeatures of every camera of the vehicle (a camera is
/// known once its CameraInfo arrived) with the same stamp (within `sync_tolerance_ns`) and the
/// HomographyEstimates of the site targets in them. An instant is estimated when it is complete or
/// `wait_timeout_ns` after its first piece arrived, whichever is first (never later: the homography
/// service may be dead, and then the rig estimator runs from the features alone); older pending
/// instants are estimated first. A camera that delivered no features for `liveness_ns`, or a homography
/// service that delivered nothing for as long, is not waited for at all. Pieces at or before the newest
/// estimated instant are stale; pieces more than `stream_restart_ns` before it restart the stream.
///
/// Primary: the selected estimator's pose; when it has none at an instant (the seed method without
/// homographies), the other estimator's, counted as "fallback.primary_from_<rig|seed>", so poses keep
/// coming while the homography service restarts.
///
/// Seed method, per localizing target T with a HomographyEstimate from camera C: the candidate (R, x_h, n)
/// whose normal is closest to the known normal n = (0, 0, 1) of the reference view (the chosen one unless
/// it is not), T_Ccur_Cref = [R, d* x_h] (eq. (26)), T_G_C = T_G_T T_T_Cref T_Ccur_Cref⁻¹,
/// T_G_V = T_G_C T_V_C⁻¹ (eqs. (28)-(29) case II for a forward camera, (37)-(38) case III for a reverse
/// one, frame-correct); a ground vehicle's pose is projected on the plane of motion (z = 0, level). Each
/// target's pose has the covariance of the first-order propagation of its corners' covariance through
/// homography and decomposition, plus its own pose's. With several targets the seed pose is their
/// information-weighted mean (on the manifold, over the free degrees of freedom); with three or more the
/// one farthest beyond χ² 99.9% is dropped once (a wrong decomposition candidate).
///
/// Rig estimator: geometry::estimateBodyPose over every corner of every localizing target seen by every
/// camera, kPlanar3Dof for a ground vehicle, kFull6Dof for an air one, started from the previous pose
/// (when at most `previous_pose_max_age_ns` old), else the seed pose, else the plane pose of one target;
/// a localizing target's own covariance is added to its corners' pixel covariance (first order, per
/// corner). An estimate with reprojection RMS above `max_rms_px` is rejected.
///
/// Chaining: when the primary estimate exists, every seen target that the map accepts (target_map.hpp,
/// depth rule) gets one pose observation. The vehicle pose for it comes only from localizing targets of
/// smaller chain depth than the observed target (recomputed on that subset when needed, so a calibrated
/// target is never observed from a pose that rests on itself). Rig: geometry::estimateTargetPose, 6 DOF,
/// from every camera that sees it at T_G_V T_V_C, started from the plane pose; seed: case IV from the
/// plane homography G_plane (T_C_T = poseFromPlaneHomography(K⁻¹ G_plane)). Its covariance adds the vehicle
/// pose's, propagated (and marked as the common part, see target_map.hpp).
///
/// Not thread-safe: the node serializes calls.

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "geometry/camera.hpp"
#include "mapping/target_map.hpp"
#include "runtime/pose_message.hpp"
#include "scenario/scenario.hpp"
#include "transport/messages.hpp"

namespace daisy::services::fusion {

using geometry::Pose;
using mapping::Matrix6;

enum class Estimator { kRig, kSeed };
const char* toString(Estimator estimator);

/// A target of the site: identity, size and, only when `surveyed: true`, its pose.
struct SiteTarget {
  mapping::TargetInfo info;
  std::optional<Pose> surveyed_T_G_T;
};

/// The site's targets. Never copies the pose of a target that is not surveyed (simulator truth).
std::vector<SiteTarget> siteTargets(const scenario::Scenario& site);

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
  /// d* when a HomographyEstimate does not carry it (m).
  double reference_distance_m = 2.0;
  std::int64_t wait_timeout_ns = 20'000'000;
  std::int64_t sync_tolerance_ns = 1'000'000;
  /// Pieces stamped further than this in the future of `now` are dropped ("future_stamp").
  std::int64_t max_future_ns = 2'000'000'000;
  /// Pieces older than this before the newest estimated instant restart the stream (a restarted
  /// simulator) instead of being dropped as stale.
  std::int64_t stream_restart_ns = 5'000'000'000;
  std::int64_t previous_pose_max_age_ns = 500'000'000;
  /// A camera that delivered no features (or a homography service that delivered nothing) for this long
  /// is not waited for: its instants are estimated as soon as the live pieces are in.
  std::int64_t liveness_ns = 1'000'000'000;
  double max_rms_px = 2.0;
  /// Target observations with a larger reprojection RMS are not fused.
  double max_target_rms_px = 2.0;
  mapping::PromotionRule promotion;
};

/// The options for vehicle `vehicle_name` of `site`. Throws std::invalid_argument naming the vehicle
/// when the site has no such vehicle.
FusionOptions fusionOptionsFor(const scenario::Scenario& site, const std::string& vehicle_name, Estimator primary);

/// One estimate of T_G_V.
struct VehicleEstimate {
  Pose T_G_V = Pose::Identity();
  Matrix6 covariance = Matrix6::Zero();
  std::vector<msg::PoseSource> sources;
  /// Largest chain depth of the targets it rests on.
  int depth = 0;
  double rms_px = 0;
};

/// What one instant produced.
struct InstantResult {
  std::int64_t stamp_ns = 0;
  /// Poses to publish: the primary (source_id) and the estimators' own (rig_source_id, seed_source_id).
  std::vector<msg::VehiclePose> poses;
  std::optional<VehicleEstimate> rig;
  std::optional<VehicleEstimate> seed;
  /// Which estimator produced the primary pose (the selected one, or the rig estimator when the
  /// seed method had no homography).
  std::optional<Estimator> primary_from;
  /// Targets whose map entry changed.
  std::vector<std::uint64_t> changed_targets;
  /// Health counter names to add 1 to ("processed.instants", "dropped.rig_rejected", ...).
  std::vector<std::string> counters;
  int cameras = 0;
  int homographies = 0;
};

/// Outcome of an input; `reason` is the counter suffix for a drop ("dropped.<reason>").
struct InputResult {
  enum class Kind { kAccepted, kIgnored, kDropped } kind = Kind::kAccepted;
  std::string reason;
  static InputResult accepted() { return {}; }
  static InputResult ignored(std::string why) { return {Kind::kIgnored, std::move(why)}; }
  static InputResult dropped(std::string why) { return {Kind::kDropped, std::move(why)}; }
};

class FusionCore {
 public:
  /// `map` holds this vehicle's earlier estimates (from --map-file) or is empty; the site's targets are
  /// added to it, its surveyed ones with the site's pose.
  FusionCore(FusionOptions options, const std::vector<SiteTarget>& site, mapping::TargetMap map = mapping::TargetMap());

  InputResult onCameraInfo(const msg::CameraInfo& info);
  InputResult onFeatures(const msg::FrameFeatures& features, std::int64_t now_ns);
  InputResult onHomography(const msg::HomographyEstimate& estimate, std::int64_t now_ns);
  /// Another source's estimate of a target (daisy/map/targets); this core's own are ignored.
  InputResult onMapTarget(const msg::TargetEstimate& estimate);

  /// Estimates every instant that is ready at `now_ns` (complete, timed out, or older than a ready one).
  std::vector<InstantResult> poll(std::int64_t now_ns);
  /// Estimates every pending instant now (end of a run).
  std::vector<InstantResult> flush();
  /// When poll() next has something to do without new input (ns), or nullopt when nothing is pending.
  std::optional<std::int64_t> nextDeadline() const;

  const mapping::TargetMap& map() const { return map_; }
  const FusionOptions& options() const { return options_; }
  /// This vehicle's estimate of `target_id` as a message (source_id = options().source_id).
  /// `fallback_stamp_ns` stamps an estimate that has none of its own (a surveyed target).
  std::optional<msg::TargetEstimate> targetEstimate(std::uint64_t target_id, std::int64_t fallback_stamp_ns) const;

 private:
  struct Camera {
    std::uint64_t id = 0;
    std::string name;
    Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
    Pose T_V_C = Pose::Identity();
    bool forward = true;
  };
  struct Pending {
    std::int64_t stamp_ns = 0;
    std::int64_t first_arrival_ns = 0;
    std::map<std::uint64_t, msg::FrameFeatures> features;  ///< by camera
    std::map<std::pair<std::uint64_t, std::uint64_t>, msg::HomographyEstimate> homographies;  ///< (camera, target)
  };
  struct Seen;

  InputResult checkStamp(std::int64_t stamp_ns, std::int64_t now_ns);
  Pending& pendingFor(std::int64_t stamp_ns, std::int64_t now_ns);
  bool complete(const Pending& pending, std::int64_t now_ns) const;
  InstantResult estimate(const Pending& pending);
  std::optional<VehicleEstimate> rigEstimate(const std::vector<Seen>& seen, const std::vector<std::size_t>& use,
                                             const std::optional<Pose>& start, std::vector<std::string>& counters) const;
  std::optional<VehicleEstimate> seedEstimate(const std::vector<Seen>& seen, const std::vector<std::size_t>& use,
                                              std::vector<std::string>& counters) const;
  void chain(const std::vector<Seen>& seen, const VehicleEstimate& primary, Estimator from,
             const std::vector<std::size_t>& localizing, std::int64_t stamp_ns, InstantResult& result);
  msg::VehiclePose poseMessage(const VehicleEstimate& estimate, std::uint64_t source_id, std::int64_t stamp_ns) const;

  FusionOptions options_;
  mapping::TargetMap map_;
  std::map<std::uint64_t, Camera> cameras_;
  std::map<std::int64_t, Pending> pending_;  ///< by stamp
  std::optional<std::int64_t> last_estimated_ns_;
  std::optional<std::pair<std::int64_t, Pose>> previous_pose_;
  std::map<std::uint64_t, std::int64_t> last_features_ns_;  ///< arrival time by camera
  std::optional<std::int64_t> last_homography_ns_;
};

/// T_T_Cref = [Rx(pi), (0, 0, d*)]: the reference view of a target (DESIGN conventions).
Pose referenceCameraInTarget(double reference_distance_m);
using runtime::toMessage;  // common/runtime/pose_message.hpp
using runtime::toPose;

}  // namespace daisy::services::fusion
