#pragma once
/// The fusion service's DDS side: daisy/camera/info, daisy/features, daisy/homography and daisy/map/targets
/// in; daisy/vehicle/pose and daisy/map/targets out; the vehicle's map file kept on disk.

#include <string>

#include "fusion/fusion_core.hpp"
#include "runtime/service.hpp"

namespace daisy::services::fusion {

struct FusionNodeOptions {
  std::string vehicle;             ///< vehicle name (required; its kind comes from the scenario)
  std::string estimator = "rig";   ///< primary estimator: rig | seed
  std::string map_file;            ///< the vehicle's map (JSON); loaded at start, written on change
  double reference_distance_m = 2.0;
  double wait_ms = 20.0;           ///< longest wait for an instant's pieces after the first arrived
  double map_publish_hz = 5.0;     ///< without map_file: most daisy/map/targets samples per target and second (status changes go at once)
  double map_save_hz = 4.0;        ///< most map file writes per second; with map_file each write publishes what it stored
  double max_position_sigma_m = 0.03;  ///< FusionOptions::max_position_sigma_m
  bool loop_closure = true;  ///< FusionOptions::loop_closure.enabled
};

/// Runs the service until a stop is requested. Throws std::runtime_error naming the problem for a bad
/// option or map file. Counters: accepted.<topic> (and the transport's received.<topic>), ignored.<reason>, dropped.<reason> (stale, future_stamp,
/// unknown_camera, unknown_target, duplicate, non_finite, invalid_camera_info, rig_failed, ...),
/// processed.instants, processed.poses, skipped.uncertain_<rig|seed>, coasted.poses, coasted.recoveries,
/// track.<decision>, processed.target_observations, latency_us.stamp_to_pose_total,
/// time_us.fusion_total, map.saves, map.save_failed.
int runFusion(runtime::Service& service, const FusionNodeOptions& options);

}  // namespace daisy::services::fusion
