#pragma once
/// Loop closure of one vehicle's chain: keyframes of the instants it localized at, a loop detected when
/// the chain comes back, and the pose graph (mapping/pose_graph.hpp) optimised then, its targets written
/// back into the vehicle's map.
///
/// - Keyframes: an instant with a published pose becomes a keyframe when the vehicle moved at least
///   keyframe_distance_m or turned keyframe_angle_rad since the last one, or sees a target the last one
///   did not. It keeps every sighting's corners (the graph is a bundle adjustment over them).
/// - A loop: a keyframe sees a target again after at least loop_min_new_targets other targets were seen
///   for the first time since it last saw it (the vehicle drove a chain away and came back), or another
///   source's first record of a target this vehicle chained arrives (an independent estimate).
/// - Optimising: surveyed targets fixed; chained and calibrated ones free, from their current estimate;
///   other sources' calibrated records of a target as priors (the best by trace, outside conflicts).
///   Targets this vehicle localizes with the fleet's fused estimate only are in the graph with that prior
///   and are not written back. At most one optimisation per min_interval_ns of stamp time.
/// - Written back (mapping::TargetMap::adoptOptimised): every own target's pose and covariance, unless
///   Ceres found no usable solution, when nothing changes. A wrong detection is the Cauchy loss's
///   (mapping/pose_graph.hpp).

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "localization/vehicle_estimate.hpp"
#include "mapping/pose_graph.hpp"
#include "mapping/target_map.hpp"

namespace daisy::localization {

struct LoopClosureOptions {
  bool enabled = true;
  double keyframe_distance_m = 0.15;
  double keyframe_angle_rad = 5.0 * 3.14159265358979323846 / 180.0;
  int loop_min_new_targets = 3;
  std::int64_t min_interval_ns = 2'000'000'000;
  /// Beyond this many keyframes every other one of the older half is dropped.
  std::size_t max_keyframes = 3000;
};

/// What closing a loop did.
struct LoopClosure {
  std::string trigger;  ///< "revisit" or "fleet"
  mapping::GraphResult graph;
  /// Own targets written back.
  std::vector<std::uint64_t> changed_targets;
  /// The optimum was not taken (graph.ok false).
  bool rejected = false;
};

class LoopCloser {
 public:
  /// `planar`: ground vehicle (keyframes in x, y, yaw). `own_source_id`: this vehicle's records in the
  /// fleet's map, which are never priors.
  LoopCloser(LoopClosureOptions options, bool planar, std::uint64_t own_source_id);

  /// After an instant with a published pose `vehicle` and its chaining: keeps a keyframe when due and
  /// notes a loop when it closes one.
  void addInstant(const mapping::TargetMap& map, const std::vector<Sighting>& sightings,
                  const VehicleEstimate& vehicle, std::int64_t stamp_ns);
  /// Another source's record of `target_id` was stored in the fleet's map.
  void noteFleetRecord(const mapping::TargetMap& map, std::uint64_t target_id, std::uint64_t source_id);

  bool pending() const { return !trigger_.empty(); }
  /// Optimises when a loop is pending and min_interval_ns has passed since the last optimisation.
  std::optional<LoopClosure> closeIfDue(mapping::TargetMap& map, std::int64_t stamp_ns);
  /// Optimises when a loop is pending, whatever the interval (end of a run).
  std::optional<LoopClosure> closeNow(mapping::TargetMap& map);

  const mapping::PoseGraph& graph() const { return graph_; }
  const LoopClosureOptions& options() const { return options_; }

 private:
  LoopClosure close(mapping::TargetMap& map);
  void thin();

  LoopClosureOptions options_;
  std::uint64_t own_source_id_;
  mapping::PoseGraph graph_;
  std::optional<Pose> last_keyframe_pose_;
  std::set<std::uint64_t> last_keyframe_targets_;
  /// Targets seen in keyframes, and the count of them when each was last seen.
  int targets_seen_ = 0;
  std::map<std::uint64_t, int> last_seen_at_;
  std::set<std::pair<std::uint64_t, std::uint64_t>> fleet_records_seen_;
  std::string trigger_;
  std::optional<std::int64_t> last_closed_ns_;
};

}  // namespace daisy::localization
