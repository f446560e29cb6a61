#pragma once
/// Which processes `daisy demo` starts, with which arguments (DESIGN.md, "Processes"): one daisy-camera
/// (--source synthetic) and one daisy-feature per camera, one daisy-homography (not for a mothership) and
/// one daisy-fusion per vehicle with cameras, one daisy-servo when drones are commanded, and daisy-sim
/// last. Pure: no processes are started here.

#include <cstdint>
#include <string>
#include <vector>

#include "command_line.hpp"
#include "scenario/scenario.hpp"
#include "supervisor.hpp"

namespace daisy::tools {

struct LaunchPlan {
  /// Every service but the simulator, in start order (cameras, features, homography, fusion).
  std::vector<ProcessSpec> services;
  /// The simulator: start it last, after setSimEpoch().
  ProcessSpec sim;
};

/// The DDS backend a service runs on: `dds` itself, or for "mixed" cyclonedds for camera and feature
/// and fastdds for the rest. `service` is "camera", "feature", "homography", "fusion", "sim".
std::string backendFor(const std::string& service, const std::string& dds);

/// The plan for `scenario` (read from `scenario_path`, given to every service) on `domain`, logs in
/// `run_dir`/logs/<instance>.log with '/' in instance names replaced by '_', fusion maps in
/// `run_dir`/maps/<vehicle>.json. Every service gets --loopback --domain --dds --scenario --instance
/// --log-level. The sim gets --rate, --on-end exit and --duration when given.
LaunchPlan buildLaunchPlan(const scenario::Scenario& scenario, const std::string& scenario_path,
                           const DemoOptions& options, std::uint32_t domain, const std::string& run_dir);

/// Adds (or replaces) --epoch-ns on the simulator's command line.
void setSimEpoch(ProcessSpec& sim, std::int64_t epoch_ns);

/// The executables the plan needs that are missing or not executable ("<path>"), in plan order.
std::vector<std::string> missingExecutables(const LaunchPlan& plan);

}  // namespace daisy::tools
