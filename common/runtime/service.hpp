#pragma once
/// What every daisy service shares: the common command line (`--help`, `--config FILE`,
/// `--scenario FILE`, `--dds`, `--domain`, the network options of runtime/network_options.hpp, `--log-level`,
/// `--instance`), logging to stderr, SIGINT/SIGTERM handling and the heartbeat.
///
///   int main(int argc, char** argv) {
///     daisy::runtime::Service service("feature", "Detects targets in one camera's images.");
///     std::string camera;
///     service.cli().add_option("--camera", camera, "camera name")->required();
///     if (auto exit_code = service.parse(argc, argv)) return *exit_code;
///     return service.run([&](daisy::runtime::Service& s) {
///       auto participant = s.makeParticipant();
///       s.startHeartbeat(participant);
///       ... create readers/writers ...
///       s.health().setState(daisy::msg::ServiceState::kRunning);
///       s.waitForStop();
///       return 0;
///     });
///   }
///
/// A bad option or file ends the process at once with one line `daisy-<name>: <problem>` and exit
/// code 2; an exception escaping the body ends it with that message and exit code 1.

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <spdlog/spdlog.h>

#include "runtime/health.hpp"
#include "runtime/network_options.hpp"
#include "runtime/stop_signal.hpp"
#include "scenario/scenario.hpp"
#include "transport/participant.hpp"

namespace daisy::runtime {

/// The options every service takes.
struct CommonOptions {
  std::string config_path;    ///< TOML file of options (any long option name as key)
  std::string scenario_path;  ///< scenario / site file (JSON, idl/scenario.proto)
  std::string dds;            ///< "fastdds" | "cyclonedds"; default from DAISY_DDS, else fastdds
  std::uint32_t domain = 0;
  NetworkOptions network;     ///< --peer, --interface, --no-multicast, --loopback, ...
  std::string log_level = "info";
  std::string instance;       ///< instance name; default the service name (plus its key option)
  double heartbeat_period_s = 1.0;
};

class HeartbeatPublisher;

class Service {
 public:
  /// Blocks SIGINT and SIGTERM in this thread and every thread started after it (DDS threads
  /// included) and waits for them on a thread of its own, so a signal only requests a stop.
  Service(std::string name, std::string description);
  ~Service();
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  /// Add service-specific options here before parse().
  CLI::App& cli() { return app_; }
  /// Names the instance after an option of the service (e.g. its camera or vehicle): without
  /// --instance, the instance becomes "<service>-<value>" once parsed. `value` must outlive parse().
  void nameInstanceBy(const std::string& value) { instance_key_ = &value; }
  /// Parses the command line (and the --config file). Returns an exit code when the process should
  /// end now (0 after --help, 2 after one line naming the bad option), nullopt to go on. Also sets up
  /// logging and loads --scenario if given.
  std::optional<int> parse(int argc, char** argv);

  /// Runs `body`, turning an exception into one line on stderr and exit code 1.
  int run(const std::function<int(Service&)>& body);

  const std::string& name() const { return name_; }
  const std::string& instanceName() const { return options_.instance; }
  const CommonOptions& options() const { return options_; }
  /// The scenario given with --scenario; nullptr when none was given.
  const scenario::Scenario* scenario() const { return scenario_.get(); }
  /// The scenario, or a std::runtime_error saying the service needs --scenario.
  const scenario::Scenario& requireScenario() const;
  spdlog::logger& log() { return *logger_; }
  Health& health() { return health_; }

  /// For a service whose samples are small (everything but images): its participant leaves Fast DDS's
  /// shared-memory transport out and talks UDP on the host too. With Debian's Fast DDS 2.9.1, a process
  /// restarted after a kill -9 could stay deaf over shared memory for 20 s (common/transport/README.md);
  /// over UDP every restart talked at once.
  void leaveSharedMemoryOut() { shared_memory_left_out_ = true; }

  transport::ParticipantOptions participantOptions() const;
  transport::Participant makeParticipant() const { return transport::Participant(participantOptions()); }
  /// Publishes a heartbeat every heartbeat_period_s (and one at once) until the service ends.
  void startHeartbeat(transport::Participant& participant);
  /// Counts a reader's transport drops (NaN, zero stamp, ...) in the heartbeat as
  /// "dropped.<prefix>.<reason>".
  template <class T>
  void watchReader(const std::string& prefix, const transport::Reader<T>& reader);

  bool stopRequested() const { return stop_.requested(); }
  /// Requests a stop from inside the service (e.g. a source ended with --on-end exit).
  void requestStop() { stop_.request(); }
  /// Waits until a stop is requested.
  void waitForStop() { stop_.wait(); }
  /// Waits at most `timeout`; true when a stop was requested.
  bool waitForStop(std::chrono::nanoseconds timeout) { return stop_.waitFor(timeout); }
  StopSignal& stopSignal() { return stop_; }

 private:
  std::string name_;
  const std::string* instance_key_ = nullptr;
  CLI::App app_;
  CommonOptions options_;
  std::unique_ptr<scenario::Scenario> scenario_;
  std::shared_ptr<spdlog::logger> logger_;
  Health health_;
  StopSignal stop_;
  std::unique_ptr<HeartbeatPublisher> heartbeat_;
  bool shared_memory_left_out_ = false;
};

/// Adds the transport's dropped_by_reason counts of `reader` to the heartbeat.
template <class T>
void Service::watchReader(const std::string& prefix, const transport::Reader<T>& reader) {
  // The source holds the reader's counters, not the reader: the last heartbeat, sent after the
  // service's readers are gone, still reads them.
  health_.addSource([prefix, source = reader.statsSource()] {
    std::vector<msg::Counter> out;
    const auto stats = source();
    out.push_back({"received." + prefix, stats.received});
    for (std::size_t i = 0; i < transport::kDropReasonCount; ++i) {
      if (stats.dropped_by_reason[i] == 0) continue;
      out.push_back({"dropped." + prefix + "." +
                         std::string(transport::dropReasonName(static_cast<transport::DropReason>(i))),
                     stats.dropped_by_reason[i]});
    }
    if (stats.callback_errors) out.push_back({"dropped." + prefix + ".callback_error", stats.callback_errors});
    return out;
  });
}

/// Nanoseconds on the system clock (CLOCK_REALTIME): what stamps and latencies are measured in.
std::int64_t nowNs();

}  // namespace daisy::runtime
