#include "servo/servo_node.hpp"

#include <chrono>
#include <map>
#include <mutex>
#include <stdexcept>

#include "runtime/ids.hpp"
#include "scenario/truth.hpp"

namespace daisy::services::servo {

int runServo(runtime::Service& service, const ServoNodeOptions& options) {
  const scenario::Scenario& scenario = service.requireScenario();
  auto& health = service.health();
  auto& log = service.log();
  struct Drone {
    std::string name;
    Eigen::Vector3d s_11;
    std::int64_t last_error_ns = 0;  // wall clock of the last error sample
    bool holding = true;
  };
  std::map<std::uint64_t, Drone> drones;
  for (const auto& t : scenario.targets) {
    if (!t.mounted()) continue;
    const auto corners = scenario::targetCornersInTarget(t);
    drones[runtime::stableId(t.mounted_on)] = {t.mounted_on, corners[0], 0, true};
  }
  if (drones.empty()) throw std::runtime_error("scenario " + scenario.name + ": no vehicle carries a target (no drone)");
  const std::uint64_t source_id = runtime::stableId(service.instanceName());

  auto participant = service.makeParticipant();
  service.startHeartbeat(participant);
  for (const char* name : {"published.commands", "commands.steer", "commands.hold", "commands.saturated",
                           "dropped.unknown_uav"})
    health.count(name, 0);
  auto writer = participant.createWriter<msg::VelocityCommand>(transport::topics::kUavCommand);
  std::mutex mutex;  // drones: the reader's callback and the watchdog
  auto publish = [&](const msg::VelocityCommand& c) {
    if (!writer.write(c)) {
      health.drop("write_failed");
      return;
    }
    health.count("published.commands");
    health.count(c.mode == msg::CommandMode::kSteer ? "commands.steer" : "commands.hold");
    if (c.saturated) health.count("commands.saturated");
  };
  auto reader = participant.createReader<msg::UavError>(
      transport::topics::kUavError, [&](transport::Sample<msg::UavError>&& s) {
        if (!s.info.valid_data) return;
        std::lock_guard<std::mutex> lock(mutex);
        auto it = drones.find(s.data.uav_id);
        if (it == drones.end()) {
          health.drop("unknown_uav");
          return;
        }
        const msg::VelocityCommand c = commandFor(s.data, it->second.s_11, options.gains, source_id);
        publish(c);
        health.count("latency_us.stamp_to_command_total",
                     static_cast<std::uint64_t>(std::max<std::int64_t>(0, runtime::nowNs() - s.data.stamp_ns) / 1000));
        Drone& d = it->second;
        d.last_error_ns = runtime::nowNs();
        if (d.holding != (c.mode == msg::CommandMode::kHold))
          log.info("{}: {}{}", d.name, c.mode == msg::CommandMode::kHold ? "hold" : "steer",
                   c.reason.empty() ? "" : " (" + c.reason + ")");
        d.holding = c.mode == msg::CommandMode::kHold;
      });
  service.watchReader("errors", reader);
  health.setState(msg::ServiceState::kRunning);
  log.info("servo of {} drones: lambda_v {} lambda_w {} 1/s, at most {} m/s and {} rad/s", drones.size(),
           options.gains.lambda_v, options.gains.lambda_w, options.gains.max_linear_mps,
           options.gains.max_angular_radps);

  const auto hold_after_ns = static_cast<std::int64_t>(options.hold_after_s * 1e9);
  while (!service.waitForStop(std::chrono::milliseconds(50))) {
    std::lock_guard<std::mutex> lock(mutex);
    const std::int64_t now = runtime::nowNs();
    for (auto& [id, d] : drones) {
      if (d.holding || d.last_error_ns == 0 || now - d.last_error_ns < hold_after_ns) continue;
      publish(holdCommand(id, source_id, now, "no errors for " + std::to_string(options.hold_after_s) + " s"));
      log.info("{}: hold (no errors for {} s)", d.name, options.hold_after_s);
      d.holding = true;
    }
  }
  return 0;
}

}  // namespace daisy::services::servo
