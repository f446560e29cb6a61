#pragma once
/// The mothership's fusion over DDS: daisy/features of its camera in; daisy/uav/error per drone and
/// daisy/vehicle/pose (each tracked drone and the mothership) out.

#include <string>

#include "fusion/uav_goal.hpp"
#include "runtime/service.hpp"

namespace daisy::services::fusion {

struct UavNodeOptions {
  std::string vehicle;     ///< the mothership
  std::string goal_file;   ///< daisy-uav-goal/1; empty: rendered from the scenario
  double max_sigma = 0.05; ///< above it a drone's errors are ambiguous
  bool free_tilt = false;  ///< do not impose level drones on the rotations
};

/// Runs until a stop is requested. Throws std::runtime_error naming the problem for a bad goal or site.
/// Counters: processed.frames, uav.tracked, uav.lost, uav.ambiguous, dropped.behind,
/// latency_us.stamp_to_error_total, time_us.uav_total.
int runUavFusion(runtime::Service& service, const UavNodeOptions& options);

/// The goal of `options` (its file, else rendered from the scenario for the mothership's camera).
/// Throws std::runtime_error naming the problem.
UavGoal loadOrRenderGoal(const scenario::Scenario& scenario, const std::string& vehicle, const std::string& goal_file);

}  // namespace daisy::services::fusion
