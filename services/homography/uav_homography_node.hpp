#pragma once
/// The homography service for a mothership over DDS: daisy/features of its camera in; daisy/uav/homography
/// out, one sample per drone and image (uav_homography_core.hpp).

#include <string>

#include "homography/uav_goal.hpp"
#include "runtime/service.hpp"

namespace daisy::services::homography {

struct UavHomographyNodeOptions {
  std::string vehicle;    ///< the mothership
  std::string goal_file;  ///< daisy-uav-goal/1; empty: rendered from the scenario
};

/// Runs until a stop is requested. Throws std::runtime_error naming the problem for a bad goal or site.
/// Counters: processed.frames, uav.tracked, uav.lost, uav.ambiguous, dropped.stale, time_us.uav_total.
int runUavHomography(runtime::Service& service, const UavHomographyNodeOptions& options);

/// The goal of `goal_file` when given, else rendered from the scenario for the mothership's camera.
/// Throws std::runtime_error naming the problem.
UavGoal loadOrRenderGoal(const scenario::Scenario& scenario, const std::string& vehicle, const std::string& goal_file);

}  // namespace daisy::services::homography
