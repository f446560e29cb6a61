#pragma once
/// The `daisy` command line: `daisy demo greenhouse|mothership [...]`, `daisy topics [...]`,
/// `daisy watch [...]`, `daisy echo TOPIC [...]`, `daisy health SERVICE [...]`,
/// `daisy scenario generate --seed N [--kind K] -o FILE`, `daisy map show|digest [FILE] [...]`,
/// `daisy detect IMAGE|DIR... [...]`. Parsing and validation only (no DDS, no processes), so that every
/// message for a bad argument is tested.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "detect.hpp"
#include "runtime/network_options.hpp"

namespace daisy::tools {

/// Options of `daisy demo`.
struct DemoOptions {
  std::string kind;            ///< greenhouse | mothership
  std::string scenario_path;   ///< default: deploy/scenarios/greenhouse-aisle.json (mothership.json)
  std::optional<double> duration_s;  ///< simulated seconds (default: the scenario's)
  std::string dds = "fastdds";       ///< fastdds | cyclonedds | mixed
  std::optional<std::uint32_t> domain;  ///< default: a free one
  std::string report_path;     ///< JSON report; empty: none written
  std::string estimator = "rig";  ///< fusion's primary estimator: rig | seed
  double rate = 1.0;           ///< simulated seconds per wall second
  std::string bin_dir;         ///< where daisy-<service> live; default: the daisy executable's directory
  std::string run_dir;         ///< logs and maps; default: a temporary directory removed at the end
  std::string log_level = "info";  ///< the services' --log-level
  double startup_timeout_s = 20.0; ///< how long to wait for every service's heartbeat before the sim starts
  std::string goal_path;       ///< mothership: the goal file (daisy-uav-goal/1) instead of one rendered from the scenario
};

/// Options of `daisy topics` and `daisy echo`.
struct InspectOptions {
  std::string dds;             ///< fastdds | cyclonedds; default $DAISY_DDS, else fastdds
  std::uint32_t domain = 0;
  runtime::NetworkOptions network;  ///< --loopback (as `daisy demo` runs the services), --peer, --config, ...
  double seconds = 3.0;        ///< topics: how long to count
  std::string topic;           ///< echo: the topic
  std::uint64_t count = 0;     ///< echo: stop after this many samples; 0: until Ctrl-C
  double timeout_s = 0;        ///< echo: stop after this many seconds; 0: no limit. health: give up (10 s)
  std::string service;         ///< health: the service instance's name in its heartbeats ("fusion/wmr1")
  double window_s = 2.0;       ///< health: heartbeats at least this far apart are compared
};

/// Options of `daisy watch`.
struct WatchOptions {
  InspectOptions join;            ///< --dds, --domain and the network options
  std::string scenario_path;      ///< errors against the simulator's truth need the scenario (its targets, sources)
  std::optional<double> duration_s;  ///< wall seconds to record; default: until Ctrl-C
  std::string report_path;        ///< JSON report; empty: none written
  std::string estimator = "rig";  ///< the fusion services' primary estimator
};

/// Options of `daisy scenario generate`.
struct GenerateOptions {
  std::string kind = "aisle";  ///< aisle | fleet | mothership
  std::uint64_t seed = 0;
  std::string output_path;     ///< the scenario file; "-" for standard output
};

/// Options of `daisy map show|digest`.
struct MapOptions {
  bool digest_only = false;  ///< digest: one line; show: every target
  std::string file;          ///< a vehicle's map file; empty: the records on daisy/map/targets
  double seconds = 2.0;      ///< how long to collect the records (late joiners get them at discovery)
};

enum class Command { kDemo, kWatch, kTopics, kEcho, kHealth, kGenerate, kMap, kDetect };

struct CommandLine {
  Command command = Command::kDemo;
  DemoOptions demo;
  InspectOptions inspect;
  WatchOptions watch;
  GenerateOptions generate;
  MapOptions map;
  DetectOptions detect;
};

/// The outcome of parsing: a command to run, or an exit code with text to print (help on stdout,
/// one line "daisy: <problem>" on stderr).
struct ParseOutcome {
  std::optional<CommandLine> command_line;
  int exit_code = 0;
  std::string stdout_text;
  std::string stderr_text;
};

/// Parses `args` (without argv[0]). `default_bin_dir` is the daisy executable's directory,
/// `default_scenario_dir` where the shipped scenarios are.
ParseOutcome parseCommandLine(const std::vector<std::string>& args, const std::string& default_bin_dir,
                              const std::string& default_scenario_dir);

/// The message type name ("VehiclePose", "Image", ...) read on `topic`, or empty when daisy has no
/// such topic. Images: daisy/camera/<camera>/image.
std::string messageTypeOfTopic(const std::string& topic);

}  // namespace daisy::tools
