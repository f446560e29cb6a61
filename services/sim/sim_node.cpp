#include "sim/sim_node.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>

#include "sim/sim_core.hpp"

namespace daisy::sim {

int runSim(runtime::Service& service, const SimOptions& options) {
  const scenario::Scenario& scenario = service.requireScenario();
  const double duration_s = options.duration_s >= 0 ? options.duration_s : lastWaypointTime(scenario);
  const std::int64_t epoch_ns = options.epoch_given ? options.epoch_ns : runtime::nowNs() + 500'000'000;

  auto participant = service.makeParticipant();
  service.startHeartbeat(participant);
  auto writer = participant.createWriter<msg::SimTruth>(transport::topics::kSimTruth);
  std::optional<transport::Writer<msg::Odometry>> odometry_writer;
  if (std::any_of(scenario.vehicles.begin(), scenario.vehicles.end(),
                  [](const scenario::Vehicle& v) { return v.odometry.has_value(); }))
    odometry_writer.emplace(participant.createWriter<msg::Odometry>(transport::topics::kVehicleOdometry));

  SimCore core(scenario, epoch_ns);
  TickSchedule schedule(scenario, duration_s);
  // Velocity commands for the drones arrive from the servo on a DDS thread; the core is the tick loop's.
  std::mutex core_mutex;
  std::optional<transport::Reader<msg::VelocityCommand>> command_reader;
  const bool any_commanded = std::any_of(scenario.vehicles.begin(), scenario.vehicles.end(),
                                         [](const scenario::Vehicle& v) { return v.commanded; });
  if (any_commanded) {
    command_reader.emplace(participant.createReader<msg::VelocityCommand>(
        transport::topics::kUavCommand, [&](transport::Sample<msg::VelocityCommand>&& s) {
          if (!s.info.valid_data) return;
          // Flown from now on the simulated clock (the command answers an image of the past).
          const double t_s = static_cast<double>(runtime::nowNs() - epoch_ns) * 1e-9 * options.rate;
          std::lock_guard<std::mutex> lock(core_mutex);
          if (core.command(s.data, t_s)) {
            service.health().count("received.commands");
          } else {
            service.health().drop("unknown_uav");
          }
        }));
    service.watchReader("commands", *command_reader);
  }
  auto& log = service.log();
  log.info("playing scenario '{}' for {:.3f} s at rate {} (epoch {} ns)", scenario.name, duration_s,
           options.rate, epoch_ns);
  service.health().setState(msg::ServiceState::kRunning);

  std::int64_t last_t_ns = 0;
  while (auto tick = schedule.next()) {
    // Wall time of this tick: the stamp, with scenario time scaled by the rate.
    const auto wall_target_ns =
        epoch_ns + static_cast<std::int64_t>(std::llround(static_cast<double>(tick->t_ns) / options.rate));
    for (;;) {
      const std::int64_t remaining_ns = wall_target_ns - runtime::nowNs();
      if (remaining_ns <= 0) break;
      if (service.waitForStop(std::chrono::nanoseconds(remaining_ns))) return 0;
    }
    if (service.stopRequested()) return 0;
    const std::int64_t late_ns = runtime::nowNs() - wall_target_ns;
    if (late_ns > 20'000'000) service.health().count("late.ticks");
    std::vector<msg::SimTruth> truths;
    std::vector<msg::Odometry> odometry;
    {
      std::lock_guard<std::mutex> lock(core_mutex);
      truths = core.truthAt(*tick);
      odometry = core.odometryAt(*tick);
    }
    for (const msg::Odometry& sample : odometry) {
      if (odometry_writer->write(sample)) {
        service.health().count("published.odometry");
      } else {
        service.health().drop("write_failed");
      }
    }
    for (const msg::SimTruth& truth : truths) {
      if (writer.write(truth)) {
        service.health().count("published.truth");
      } else {
        service.health().drop("write_failed");
      }
    }
    service.health().count("published.ticks");
    log.debug("tick t = {:.3f} s: {} truths, woke {:.0f} us late, written {:.0f} us after the stamp",
              static_cast<double>(tick->t_ns) * 1e-9, truths.size(), static_cast<double>(late_ns) * 1e-3,
              static_cast<double>(runtime::nowNs() - wall_target_ns) * 1e-3);
    last_t_ns = tick->t_ns;
  }
  log.info("scenario ended at t = {:.3f} s", static_cast<double>(last_t_ns) * 1e-9);
  if (options.on_end == "wait") {
    service.health().setState(msg::ServiceState::kRunning, "scenario ended");
    service.waitForStop();
  }
  return 0;
}

}  // namespace daisy::sim
