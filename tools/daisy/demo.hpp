#pragma once
/// `daisy demo`: picks a free DDS domain, starts every service as its own process, starts the
/// simulator once every service's heartbeat was seen, records poses, map targets, detections and
/// heartbeats over DDS, stops everything, prints the summary and writes the report.

#include "command_line.hpp"
#include "runtime/stop_signal.hpp"

namespace daisy::tools {

/// Runs the demo. Returns the process exit code: 0, 1 when a service died unexpectedly (or the
/// simulator failed), 2 for bad options or files, 128 + signal when interrupted.
int runDemo(const DemoOptions& options, runtime::StopSignal& stop);

}  // namespace daisy::tools
