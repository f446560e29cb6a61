#pragma once
/// `daisy watch`: joins a running daisy system (daisy demo's, a compose deployment, robots on a LAN),
/// records what it publishes, and at the end prints the summary `daisy demo` prints and writes the same
/// report; truth comes from the simulator (daisy/sim/truth) when one runs. `daisy demo` records through
/// the same RunMonitor and reports through the same reportRun, so there is one report.

#include <atomic>
#include <memory>
#include <optional>
#include <string>

#include "command_line.hpp"
#include "report.hpp"
#include "runtime/stop_signal.hpp"
#include "transport/participant.hpp"

namespace daisy::tools {

/// daisy's own subscriptions on a domain: heartbeats from the start, the rest after subscribeRun().
struct RunMonitor {
  std::unique_ptr<transport::Participant> participant;
  std::optional<transport::Reader<msg::Heartbeat>> heartbeats;
  std::optional<transport::Reader<msg::VehiclePose>> poses;
  std::optional<transport::Reader<msg::TargetEstimate>> targets;
  std::optional<transport::Reader<msg::FrameFeatures>> features;
  std::optional<transport::Reader<msg::UavError>> uav;
  std::optional<transport::Reader<msg::VelocityCommand>> commands;
  std::optional<transport::Reader<msg::SimTruth>> truth;
  std::atomic<std::uint64_t> heartbeat_count{0};
  std::atomic<std::uint64_t> truth_count{0};
};

/// Joins with `options` and listens for heartbeats (into `recorder` when given). With
/// `require_quiet_ms` > 0, gives up (nullptr) when a heartbeat arrives within that time: the domain is in use.
std::unique_ptr<RunMonitor> joinDomain(const transport::ParticipantOptions& options, int require_quiet_ms,
                                       RunRecorder* recorder);
/// Records poses, map targets, detections, UAV errors, commands and the simulator's truth into `recorder`.
void subscribeRun(RunMonitor& monitor, RunRecorder& recorder);

/// Builds the report with `truth`, prints its summary and writes it to `report_path` (when not empty);
/// `tool` ("daisy demo", "daisy watch") heads both. Returns false when the report could not be written.
bool reportRun(const RunRecorder& recorder, const VehicleTruthFn& truth, const std::string& report_path,
               const std::string& tool);

/// Runs `daisy watch`. Returns 0, 1 when nothing was received, 2 for bad options or files.
int runWatch(const WatchOptions& options, runtime::StopSignal& stop);

}  // namespace daisy::tools
