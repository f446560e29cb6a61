#pragma once
/// The target map of one vehicle (daisy-chaining, greenhouse paper section 3 case IV, done as an
/// estimate): per target its pose T_G_T in G with covariance, fused over every observation, its status
/// (surveyed, chained, calibrated), and the estimates other sources (vehicles) published of it.
///
/// Fusion (on the manifold, left perturbation in G as geometry/pose_estimation.hpp: t <- t + δt,
/// R <- exp([δθ]x) R, vectors ordered (δt, δθ)): every observation z_k with covariance Σ_k updates the
/// information Λ <- Λ + Σ_k⁻¹ and the mean by one Gauss-Newton step, T <- exp(Λ⁻¹ Σ_k⁻¹ (z_k ⊖ T)) T.
/// Observations of one target share the error of the vehicle poses they came from (the chain's parent
/// targets) and the detector's error for the target's corners, which information-weighting would
/// average away; the observation therefore says which part of Σ_k is that common part, and the
/// reported covariance is Λ⁻¹ + the smallest common part seen (conservative: the chain's error does not
/// shrink with more sightings from the same parents, nor below what one view of the target gives).
///
/// Promotion rule (documented, PromotionRule): chained after the first accepted observation;
/// calibrated when it has >= min_observations observations and the reported covariance's position
/// standard deviation (square root of the largest eigenvalue of the 3x3 position block) is at most
/// max_position_sigma_m and the rotation's at most max_rotation_sigma_rad. Only surveyed and
/// calibrated targets localize a vehicle.
///
/// Chain depth: surveyed targets have depth 0; an observation made from a vehicle pose that rests on
/// localizing targets of largest depth k gives depth k + 1, and a target keeps the smallest depth it was
/// given. A target accepts observations only from poses resting on targets of smaller depth than its
/// own, so a revisited calibrated target is re-estimated (loop closure toward the surveyed target)
/// without feeding back on itself through its descendants.
///
/// Other sources: every source's published estimate (this vehicle's own included, as published) is a
/// record of the fleet's fused map (mapping/fused_map.hpp), never fused into this vehicle's own
/// observations (which would count the same evidence twice). A target localizes with this vehicle's
/// own estimate when that is surveyed or calibrated; otherwise with the fused map's estimate when that is.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "geometry/camera.hpp"
#include "mapping/fused_map.hpp"
#include "mapping/map_record.hpp"

namespace daisy::mapping {

/// What the site says of a target: identity and size (never its pose unless surveyed).
struct TargetInfo {
  std::uint64_t target_id = 0;  ///< runtime::targetKey(family, code)
  std::string name;
  std::string family;  ///< "apriltag36h11" or "colour"
  std::uint32_t code = 0;
  double width_m = 0;   ///< along the target's x
  double height_m = 0;  ///< along the target's y
};

/// Corners s_i in the target frame, DESIGN.md order: (-w/2, h/2), (w/2, h/2), (w/2, -h/2), (-w/2, -h/2).
std::array<Eigen::Vector3d, 4> targetCorners(const TargetInfo& info);

struct PromotionRule {
  int min_observations = 5;
  double max_position_sigma_m = 0.01;
  double max_rotation_sigma_rad = 1.0 * 3.14159265358979323846 / 180.0;
  /// An observation whose Mahalanobis distance² to the current estimate (covariances summed) exceeds
  /// this is rejected as an outlier, once the target has at least min_observations (χ²(6) 99.99%: 27.9).
  double outlier_chi2 = 27.9;
};

/// One pose observation of a target from a localized vehicle.
struct TargetObservation {
  Pose T_G_T = Pose::Identity();
  /// Total covariance over (δt, δθ) in G.
  Matrix6 covariance = Matrix6::Identity();
  /// The part of `covariance` shared with other observations of the target, which does not average down:
  /// the vehicle pose's, and the corners' (localization::targetObservation).
  Matrix6 common_covariance = Matrix6::Zero();
  /// Largest chain depth of the targets the vehicle pose rests on.
  int localizer_depth = 0;
  std::int64_t stamp_ns = 0;
};

/// This vehicle's estimate of one target.
struct MapEntry {
  TargetInfo info;
  TargetStatus status = TargetStatus::kUnknown;
  Pose T_G_T = Pose::Identity();
  /// Reported covariance (Λ⁻¹ + common part); zero for surveyed targets.
  Matrix6 covariance = Matrix6::Zero();
  /// Λ: sum of the observations' information.
  Matrix6 information = Matrix6::Zero();
  /// Smallest (by trace) common covariance among the observations.
  Matrix6 common_covariance = Matrix6::Zero();
  int observation_count = 0;
  std::uint64_t revision = 0;
  int depth = kNoDepth;
  std::int64_t stamp_ns = 0;
  /// Calibrated by a pose graph (TargetMap::adoptOptimised): observations no longer move it; the next
  /// optimisation does.
  bool optimised = false;
  static constexpr int kNoDepth = std::numeric_limits<int>::max() / 2;

  bool localizes() const { return status == TargetStatus::kSurveyed || status == TargetStatus::kCalibrated; }
  /// sqrt of the largest eigenvalue of the position block of `covariance` (m).
  double positionSigma() const;
  /// sqrt of the largest eigenvalue of the rotation block of `covariance` (rad).
  double rotationSigma() const;
};

/// The pose a target localizes a vehicle with.
struct Localizer {
  Pose T_G_T = Pose::Identity();
  Matrix6 covariance = Matrix6::Zero();
  int depth = 0;
  /// Whether it is the fleet's fused estimate rather than this vehicle's own.
  bool from_fleet = false;
};

enum class ObserveResult {
  kFused,           ///< the observation updated the estimate
  kUnknownTarget,   ///< not in the map
  kSurveyed,        ///< surveyed targets are not re-estimated
  kDepthRejected,   ///< the vehicle pose rests on targets at least as deep as this one
  kNonFinite,       ///< NaN/inf or a covariance that is not positive definite
  kOutlier,         ///< beyond PromotionRule::outlier_chi2
  kOptimised,       ///< the pose graph holds the estimate (MapEntry::optimised)
};
const char* toString(ObserveResult result);

class TargetMap {
 public:
  explicit TargetMap(PromotionRule rule = {}) : rule_(rule) {}

  /// Adds a target of the site with unknown pose (status kUnknown). Keeps an existing entry's estimate.
  void addTarget(const TargetInfo& info);
  /// Adds (or overwrites) a surveyed target: pose known exactly, depth 0.
  void addSurveyed(const TargetInfo& info, const Pose& T_G_T);

  const MapEntry* find(std::uint64_t target_id) const;
  const std::map<std::uint64_t, MapEntry>& entries() const { return entries_; }
  const PromotionRule& rule() const { return rule_; }

  /// Whether an observation of `target_id` from a pose resting on targets of depth `localizer_depth`
  /// would be considered (it is known, not surveyed, and deeper than the localizers).
  bool accepts(std::uint64_t target_id, int localizer_depth) const;
  /// Fuses one observation; promotes by the rule. Bumps the entry's revision when fused.
  ObserveResult observe(std::uint64_t target_id, const TargetObservation& observation);

  /// Records a source's published estimate in the fleet's fused map (replacing that source's older
  /// record). kInvalid also when the target is not in the map.
  RecordResult mergeExternal(std::uint64_t target_id, const ExternalEstimate& estimate);
  const FusedMap& fleet() const { return fleet_; }

  /// The pose to localize with (see the rule in the file comment); nullopt when none.
  std::optional<Localizer> localizer(std::uint64_t target_id) const;

  /// Sum of every entry's revision: changes whenever any estimate or status changes.
  std::uint64_t revision() const { return revision_; }

  /// Takes a pose graph's optimum for a target this vehicle observed (loop closure,
  /// localization/loop_closure.hpp): its pose and covariance, and promotes by the rule. A target that is
  /// then calibrated is the graph's (MapEntry::optimised): the filter's observations, which rest on
  /// vehicle poses from the targets of the moment, would pull it back toward the drift the graph
  /// removed and shrink a covariance that already counts every sighting (generated fleet 5: fused-map
  /// NEES 9.8 when they went on). A chained one goes on with the filter, the covariance split evenly
  /// between information and common part. Bumps the revision. False, and nothing changed, for a surveyed
  /// or never observed target or a covariance that is not positive definite.
  bool adoptOptimised(std::uint64_t target_id, const Pose& T_G_T, const Matrix6& covariance);
  /// Replaces own estimates by those of `other` for targets known here (used on load), each at the next
  /// revision; surveyed targets of this map keep their surveyed pose.
  void adoptEstimates(const TargetMap& other);
  /// Inserts an entry as is (loading a file).
  void restoreEntry(const MapEntry& entry);

 private:
  void updateReportedCovariance(MapEntry& entry) const;
  void promote(MapEntry& entry) const;

  PromotionRule rule_;
  std::map<std::uint64_t, MapEntry> entries_;
  FusedMap fleet_;
  std::uint64_t revision_ = 0;
};

}  // namespace daisy::mapping
