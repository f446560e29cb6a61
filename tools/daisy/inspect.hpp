#pragma once
/// `daisy topics`, `daisy echo` and `daisy health`: looking at a live system over DDS.

#include "command_line.hpp"
#include "runtime/stop_signal.hpp"

namespace daisy::tools {

/// For every topic of DESIGN.md's table and every camera image topic named in CameraInfo samples:
/// matched writers, samples and samples/s over --seconds. Returns the exit code.
int runTopics(const InspectOptions& options, runtime::StopSignal& stop);

/// One JSON object per sample of options.topic on stdout. Returns the exit code.
int runEcho(const InspectOptions& options, runtime::StopSignal& stop);

/// Waits for two heartbeats of options.service at least options.window_s apart (at most
/// options.timeout_s) and prints judgeHealth's verdict (health_check.hpp). 0 healthy, 1 not.
int runHealth(const InspectOptions& options, runtime::StopSignal& stop);

/// `daisy map show|digest`: the fused map of a map file, or of every record on daisy/map/targets within
/// `map.seconds`, printed on stdout. Exit 1 when the file does not load.
int runMap(const MapOptions& map, const InspectOptions& options, runtime::StopSignal& stop);

}  // namespace daisy::tools
