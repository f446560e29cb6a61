#pragma once
/// The mothership's fusion over DDS: daisy/uav/homography of its camera in (one sample per drone and
/// image, from the homography service); daisy/uav/error per drone and daisy/vehicle/pose (each tracked
/// drone and the mothership) out.

#include <string>

#include "runtime/service.hpp"

namespace daisy::services::fusion {

struct UavNodeOptions {
  std::string vehicle;     ///< the mothership
  double max_sigma = 0.05; ///< above it a drone's errors are ambiguous
  bool free_tilt = false;  ///< do not impose level drones on the rotations
};

/// Runs until a stop is requested. Throws std::runtime_error naming the problem for a bad site.
/// Counters: processed.homographies, uav.tracked, uav.lost, uav.ambiguous, mothership.<started, consistent,
/// outlier, reinitialised, ambiguous>, dropped.stale, latency_us.stamp_to_error_total,
/// time_us.uav_total.
int runUavFusion(runtime::Service& service, const UavNodeOptions& options);

}  // namespace daisy::services::fusion
