#include "watch.hpp"

#include <chrono>
#include <cstdio>
#include <iostream>
#include <thread>

#include "runtime/atomic_file.hpp"
#include "runtime/network_options.hpp"
#include "runtime/service.hpp"
#include "scenario/loader.hpp"

namespace daisy::tools {

std::unique_ptr<RunMonitor> joinDomain(const transport::ParticipantOptions& options, int require_quiet_ms,
                                       RunRecorder* recorder) {
  auto monitor = std::make_unique<RunMonitor>();
  monitor->participant = std::make_unique<transport::Participant>(options);
  RunMonitor* m = monitor.get();
  monitor->heartbeats.emplace(monitor->participant->createReader<msg::Heartbeat>(
      transport::topics::kHeartbeat, [m, recorder](transport::Sample<msg::Heartbeat>&& s) {
        m->heartbeat_count.fetch_add(1);
        if (recorder && s.info.valid_data) recorder->addHeartbeat(s.data);
      }));
  if (require_quiet_ms > 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(require_quiet_ms));
    if (monitor->heartbeat_count.load() > 0) return nullptr;
  }
  return monitor;
}

void subscribeRun(RunMonitor& m, RunRecorder& recorder) {
  transport::Participant& p = *m.participant;
  m.poses.emplace(p.createReader<msg::VehiclePose>(transport::topics::kVehiclePose,
                                                   [&recorder](transport::Sample<msg::VehiclePose>&& s) {
                                                     if (s.info.valid_data) recorder.addPose(s.data, runtime::nowNs());
                                                   }));
  m.targets.emplace(p.createReader<msg::TargetEstimate>(transport::topics::kMapTargets,
                                                        [&recorder](transport::Sample<msg::TargetEstimate>&& s) {
                                                          if (s.info.valid_data) recorder.addTarget(s.data);
                                                        }));
  m.features.emplace(p.createReader<msg::FrameFeatures>(transport::topics::kFeatures,
                                                        [&recorder](transport::Sample<msg::FrameFeatures>&& s) {
                                                          if (s.info.valid_data) recorder.addFeatures(s.data);
                                                        }));
  m.uav.emplace(p.createReader<msg::UavError>(transport::topics::kUavError,
                                              [&recorder](transport::Sample<msg::UavError>&& s) {
                                                if (s.info.valid_data) recorder.addUavError(s.data, runtime::nowNs());
                                              }));
  m.commands.emplace(p.createReader<msg::VelocityCommand>(
      transport::topics::kUavCommand, [&recorder](transport::Sample<msg::VelocityCommand>&& s) {
        if (s.info.valid_data) recorder.addCommand(s.data, runtime::nowNs());
      }));
  RunMonitor* mp = &m;
  m.truth.emplace(p.createReader<msg::SimTruth>(transport::topics::kSimTruth,
                                                [mp, &recorder](transport::Sample<msg::SimTruth>&& s) {
                                                  mp->truth_count.fetch_add(1);
                                                  if (s.info.valid_data) recorder.addTruth(s.data);
                                                }));
}

bool reportRun(const RunRecorder& recorder, const VehicleTruthFn& truth, const std::string& report_path,
               const std::string& tool) {
  nlohmann::json report = recorder.buildReport(truth);
  report["tool"] = tool;
  std::cout << summaryText(report) << std::flush;
  if (report_path.empty()) return true;
  if (const std::string problem = runtime::writeFileAtomically(report_path, report.dump(1) + "\n"); !problem.empty()) {
    std::fprintf(stderr, "daisy: cannot write the report: %s\n", problem.c_str());
    return false;
  }
  std::cout << "report: " << report_path << "\n";
  return true;
}

int runWatch(const WatchOptions& options, runtime::StopSignal& stop) {
  scenario::Scenario scenario;  // without --scenario: no vehicle is known, only counts are reported
  if (!options.scenario_path.empty()) {
    scenario::ScenarioLoadResult loaded = scenario::loadScenario(options.scenario_path);
    if (!loaded.ok()) {
      std::fprintf(stderr, "daisy: %s\n", loaded.message().c_str());
      return 2;
    }
    scenario = std::move(*loaded.scenario);
  }
  RunInfo info;
  info.scenario_name = scenario.name;
  info.dds = options.join.dds;
  info.estimator = options.estimator;
  info.domain = options.join.domain;
  // Scenario time is not known outside the simulator: stamps stand for it (epoch 0), and truth comes
  // from the simulator's own messages, matched by stamp.
  info.epoch_ns = 0;
  info.rate = 1.0;
  RunRecorder recorder(scenario, info);
  std::unique_ptr<RunMonitor> monitor;
  try {
    const transport::ParticipantOptions participant =
        runtime::participantOptionsFor(*transport::parseBackend(options.join.dds), options.join.domain, "daisy-watch",
                                       options.join.network);
    if (const std::string problem = participant.validate(); !problem.empty()) {
      std::fprintf(stderr, "daisy: watch: %s\n", problem.c_str());
      return 2;
    }
    monitor = joinDomain(participant, 0, &recorder);
    subscribeRun(*monitor, recorder);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "daisy: cannot join DDS: %s\n", e.what());
    return 2;
  }
  std::fprintf(stderr, "daisy watch: DDS domain %u on %s%s%s\n", options.join.domain, options.join.dds.c_str(),
               scenario.name.empty() ? "" : ", scenario ", scenario.name.c_str());
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto next_progress = start + std::chrono::seconds(5);
  while (!stop.requested()) {
    const auto now = Clock::now();
    if (options.duration_s && now - start >= std::chrono::duration<double>(*options.duration_s)) break;
    if (now >= next_progress) {
      next_progress += std::chrono::seconds(5);
      std::fprintf(stderr, "daisy watch: %5.1f s, %zu poses, %llu heartbeats, %llu truth samples received\n",
                   std::chrono::duration<double>(now - start).count(), recorder.poseCount(),
                   static_cast<unsigned long long>(monitor->heartbeat_count.load()),
                   static_cast<unsigned long long>(monitor->truth_count.load()));
    }
    stop.waitFor(std::chrono::milliseconds(100));
  }
  const std::size_t poses = recorder.poseCount();
  monitor.reset();  // stop receiving before the report
  const bool written = reportRun(
      recorder, [&](const std::string& vehicle, double t_s) { return recorder.recordedTruth(vehicle, t_s); },
      options.report_path, "daisy watch");
  if (!written) return 1;
  if (poses == 0) {
    std::fprintf(stderr, "daisy watch: no pose received\n");
    return 1;
  }
  return 0;
}

}  // namespace daisy::tools
