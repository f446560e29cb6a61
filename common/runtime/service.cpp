#include "runtime/service.hpp"
#include "runtime/number_checks.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include "runtime/ids.hpp"
#include "scenario/loader.hpp"

namespace daisy::runtime {

std::int64_t nowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

namespace {
std::string hostName() {
  char buffer[256] = {};
  if (gethostname(buffer, sizeof(buffer) - 1) != 0) return "unknown";
  return buffer;
}
}  // namespace

/// Writes the service's heartbeat every period on its own thread, and a last one (state stopping)
/// when it ends.
class HeartbeatPublisher {
 public:
  HeartbeatPublisher(transport::Participant& participant, const std::string& service_name,
                     const std::string& instance_name, Health& health, double period_s)
      : writer_(participant.createWriter<msg::Heartbeat>(transport::topics::kHeartbeat)),
        health_(health),
        period_(std::chrono::nanoseconds(static_cast<std::int64_t>(period_s * 1e9))) {
    base_.service_id = stableId(instance_name);
    base_.instance_id = (static_cast<std::uint64_t>(nowNs()) & 0xffffffff00000000ULL) ^
                        (static_cast<std::uint64_t>(getpid()) << 8) ^ stableId(instance_name + "/instance");
    base_.service_name = instance_name;
    base_.detail = service_name;
    base_.host = hostName();
    base_.pid = static_cast<std::uint32_t>(getpid());
    thread_ = std::thread([this] { loop(); });
  }
  ~HeartbeatPublisher() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    cv_.notify_all();
    thread_.join();
    publish(msg::ServiceState::kStopping);
  }

  void publish(std::optional<msg::ServiceState> state_override = std::nullopt) {
    msg::Heartbeat beat = base_;
    beat.stamp_ns = nowNs();
    beat.sequence_number = ++sequence_;
    beat.state = state_override.value_or(health_.state());
    const std::string detail = health_.detail();
    if (!detail.empty()) beat.detail = detail;
    beat.counters = health_.snapshot();
    writer_.write(beat);
  }

 private:
  void loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!done_) {
      lock.unlock();
      publish();
      lock.lock();
      cv_.wait_for(lock, period_, [&] { return done_; });
    }
  }

  transport::Writer<msg::Heartbeat> writer_;
  Health& health_;
  std::chrono::nanoseconds period_;
  msg::Heartbeat base_;
  std::uint64_t sequence_ = 0;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool done_ = false;
  std::thread thread_;
};

Service::Service(std::string name, std::string description) : name_(std::move(name)), app_(std::move(description), "daisy-" + name_) {
  if (const char* env = std::getenv("DAISY_DDS")) options_.dds = env;
  if (options_.dds.empty()) options_.dds = "fastdds";
  // The environment gives defaults (as compose files set them once for every service): the command line
  // comes first, then --config files, then DAISY_*.
  const char* config_env = std::getenv("DAISY_CONFIG");
  app_.set_config("--config", config_env ? config_env : "",
                  "Read options from a TOML file (keys are the long option names); repeatable (default: $DAISY_CONFIG)")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app_.allow_config_extras(CLI::config_extras_mode::error);
  app_.add_option("--scenario", options_.scenario_path, "Scenario / site file (JSON; default: $DAISY_SCENARIO)")
      ->check(CLI::ExistingFile)
      ->envname("DAISY_SCENARIO");
  app_.add_option("--dds", options_.dds, "DDS vendor: fastdds or cyclonedds (default: $DAISY_DDS, else fastdds)")
      ->check(CLI::IsMember({"fastdds", "cyclonedds"}));
  app_.add_option("--domain", options_.domain, "DDS domain id (0-232; default: $DAISY_DOMAIN, else 0)")
      ->check(CLI::Range(0, 232))
      ->envname("DAISY_DOMAIN");
  addNetworkOptions(app_, options_.network);
  app_.add_option("--log-level", options_.log_level, "trace, debug, info, warn, error or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  app_.add_option("--instance", options_.instance, "Instance name in heartbeats and logs (default: the service's)");
  app_.add_option("--heartbeat-period", options_.heartbeat_period_s, "Seconds between heartbeats")
      ->check(runtime::finiteRange(0.05, 60.0));
}

Service::~Service() {
  heartbeat_.reset();
}

std::optional<int> Service::parse(int argc, char** argv) {
  const std::string program = "daisy-" + name_;
  if (const char* config_env = std::getenv("DAISY_CONFIG"); config_env && !std::filesystem::is_regular_file(config_env)) {
    std::cerr << program << ": DAISY_CONFIG: " << config_env << " is not a file\n";
    return 2;
  }
  try {
    app_.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    std::cout << app_.help();
    return 0;
  } catch (const CLI::CallForAllHelp& e) {
    std::cout << app_.help("", CLI::AppFormatMode::All);
    return 0;
  } catch (const CLI::ParseError& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return 2;
  }
  if (options_.instance.empty()) {
    options_.instance = instance_key_ != nullptr && !instance_key_->empty() ? name_ + "-" + *instance_key_ : name_;
  }
  spdlog::drop(options_.instance);
  logger_ = spdlog::stderr_color_mt(options_.instance);
  logger_->set_pattern("%Y-%m-%dT%H:%M:%S.%e %n %^%l%$: %v");
  logger_->set_level(spdlog::level::from_str(options_.log_level));
  if (!options_.scenario_path.empty()) {
    auto loaded = scenario::loadScenario(options_.scenario_path);
    if (!loaded.ok()) {
      std::cerr << program << ": " << loaded.message() << "\n";
      return 2;
    }
    scenario_ = std::make_unique<scenario::Scenario>(std::move(*loaded.scenario));
  }
  std::string problem;
  try {
    problem = participantOptions().validate();
  } catch (const std::exception& e) {
    problem = e.what();
  }
  if (!problem.empty()) {
    std::cerr << program << ": " << problem << "\n";
    return 2;
  }
  return std::nullopt;
}

int Service::run(const std::function<int(Service&)>& body) {
  try {
    const int code = body(*this);
    health_.setState(msg::ServiceState::kStopping);
    heartbeat_.reset();
    return code;
  } catch (const std::exception& e) {
    std::cerr << "daisy-" << name_ << ": " << e.what() << "\n";
  } catch (...) {
    std::cerr << "daisy-" << name_ << ": unknown error\n";
  }
  heartbeat_.reset();
  return 1;
}

const scenario::Scenario& Service::requireScenario() const {
  if (!scenario_) throw std::runtime_error("--scenario FILE is required");
  return *scenario_;
}

transport::ParticipantOptions Service::participantOptions() const {
  const auto backend = transport::parseBackend(options_.dds).value_or(transport::Backend::kFastDds);
  NetworkOptions network = options_.network;
  if (shared_memory_left_out_) network.no_shared_memory = true;
  return participantOptionsFor(backend, options_.domain, "daisy-" + (options_.instance.empty() ? name_ : options_.instance),
                               network);
}

void Service::startHeartbeat(transport::Participant& participant) {
  heartbeat_ = std::make_unique<HeartbeatPublisher>(participant, name_, options_.instance, health_,
                                                    options_.heartbeat_period_s);
}

}  // namespace daisy::runtime
