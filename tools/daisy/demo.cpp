#include "demo.hpp"

#include <algorithm>
#include <atomic>
#include <csignal>
#include <sys/wait.h>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits.h>
#include <memory>
#include <optional>
#include <set>
#include <thread>

#include "domain_lock.hpp"
#include "launch_plan.hpp"
#include "report.hpp"
#include "runtime/service.hpp"
#include "scenario/loader.hpp"
#include "supervisor.hpp"
#include "watch.hpp"
#include "transport/participant.hpp"

namespace daisy::tools {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// A candidate domain is free when no heartbeat arrives on it within this time.
constexpr int kProbeQuietMs = 500;
/// The simulator's t = 0 is this far after its start: time for it to join and match the services.
constexpr std::int64_t kEpochLeadNs = 1'500'000'000;
/// Pause between starting two services, so that they do not all load their scenario and join DDS in
/// the same instant on a 2-core machine (0.2 s x 6 services for the aisle).
constexpr auto kStartInterval = std::chrono::milliseconds(200);
/// After the simulator's last tick: time for the last frames to reach fusion and the map.
constexpr auto kDrain = std::chrono::milliseconds(1500);

transport::ParticipantOptions monitorOptions(const std::string& backend, std::uint32_t domain) {
  transport::ParticipantOptions options =
      transport::ParticipantOptions::loopback(*transport::parseBackend(backend), domain);
  options.name = "daisy-demo";
  return options;
}

std::string absolutePath(const std::string& path) {
  char resolved[PATH_MAX];
  return ::realpath(path.c_str(), resolved) ? std::string(resolved) : path;
}

std::string tailOf(const std::string& path, std::size_t lines) {
  std::ifstream in(path);
  std::vector<std::string> kept;
  for (std::string line; std::getline(in, line);) {
    kept.push_back(line);
    if (kept.size() > lines) kept.erase(kept.begin());
  }
  std::string out;
  for (const std::string& line : kept) out += "    " + line + "\n";
  return out;
}

double scenarioEnd(const scenario::Scenario& scenario) {
  double end = 0;
  for (const scenario::Vehicle& v : scenario.vehicles) end = std::max(end, v.trajectory.back().t_s);
  return end;
}

}  // namespace

int runDemo(const DemoOptions& options, runtime::StopSignal& stop) {
  if (!fs::exists(options.scenario_path)) {
    std::fprintf(stderr, "daisy: demo %s: no scenario %s; give --scenario FILE\n", options.kind.c_str(),
                 options.scenario_path.c_str());
    return 2;
  }
  const scenario::ScenarioLoadResult loaded = scenario::loadScenario(options.scenario_path);
  if (!loaded.ok()) {
    std::fprintf(stderr, "daisy: %s\n", loaded.message().c_str());
    return 2;
  }
  const scenario::Scenario& scenario = *loaded.scenario;
  const std::string scenario_path = absolutePath(options.scenario_path);

  // Run directory: logs and maps.
  std::string run_dir = options.run_dir;
  const bool temporary_run_dir = run_dir.empty();
  if (temporary_run_dir) {
    char pattern[] = "/tmp/daisy-demo-XXXXXX";
    if (!::mkdtemp(pattern)) {
      std::fprintf(stderr, "daisy: cannot create a temporary directory: %s\n", std::strerror(errno));
      return 2;
    }
    run_dir = pattern;
  }
  std::error_code ec;
  fs::create_directories(run_dir + "/logs", ec);
  fs::create_directories(run_dir + "/maps", ec);
  if (ec) {
    std::fprintf(stderr, "daisy: --run-dir %s: %s\n", run_dir.c_str(), ec.message().c_str());
    return 2;
  }
  auto cleanup = [&](bool keep) {
    if (temporary_run_dir && !keep) fs::remove_all(run_dir, ec);
  };

  DemoOptions plan_options = options;
  if (!plan_options.goal_path.empty()) plan_options.goal_path = absolutePath(plan_options.goal_path);
  LaunchPlan plan = buildLaunchPlan(scenario, scenario_path, plan_options, 0, run_dir);
  if (const auto missing = missingExecutables(plan); !missing.empty()) {
    std::string list;
    for (const std::string& m : missing) list += " " + m;
    std::fprintf(stderr, "daisy: missing service executables (build them first, or give --bin-dir):%s\n", list.c_str());
    cleanup(false);
    return 2;
  }

  // Domain: the one given, or the first free one.
  const std::string monitor_backend = backendFor("fusion", options.dds);
  RunInfo info;
  info.scenario_name = scenario.name;
  info.dds = options.dds;
  info.estimator = options.estimator;
  info.rate = options.rate;
  auto recorder_ptr = std::make_unique<RunRecorder>(scenario, info);
  std::optional<DomainLock> lock;
  std::unique_ptr<RunMonitor> monitor;
  try {
    if (options.domain) {
      lock = DomainLock::tryLock(*options.domain);
      if (!lock) {
        std::fprintf(stderr, "daisy: --domain %u: another daisy demo holds /tmp/daisy-domain-%u.lock\n",
                     *options.domain, *options.domain);
        cleanup(false);
        return 2;
      }
      monitor = joinDomain(monitorOptions(monitor_backend, *options.domain), 0, recorder_ptr.get());
    } else {
      for (std::uint32_t candidate : domainCandidates()) {
        if (stop.requested()) break;
        lock = DomainLock::tryLock(candidate);
        if (!lock) continue;
        monitor = joinDomain(monitorOptions(monitor_backend, candidate), kProbeQuietMs, recorder_ptr.get());
        if (monitor) break;
        lock.reset();
      }
      if (!monitor) {
        std::fprintf(stderr, "daisy: no free DDS domain found (every candidate is locked or has heartbeats)\n");
        cleanup(false);
        return 2;
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "daisy: cannot join DDS: %s\n", e.what());
    cleanup(false);
    return 2;
  }
  const std::uint32_t domain = lock->domain();
  info.domain = domain;
  RunRecorder& recorder = *recorder_ptr;
  recorder_ptr->setInfo(info);
  plan = buildLaunchPlan(scenario, scenario_path, plan_options, domain, run_dir);
  subscribeRun(*monitor, recorder);

  std::fprintf(stderr, "daisy demo %s: scenario %s, %zu services + sim on %s, DDS domain %u, logs in %s/logs\n",
               options.kind.c_str(), scenario.name.c_str(), plan.services.size(), options.dds.c_str(), domain,
               run_dir.c_str());

  Supervisor supervisor;
  std::vector<int> restarts;
  int exit_code = 0;
  bool interrupted = false;
  auto reportDeaths = [&](const std::vector<std::size_t>& ended) {
    for (std::size_t i : ended) {
      const ChildState& child = supervisor.children()[i];
      if (child.stop_requested) continue;
      const bool normal_sim_end = child.name == "sim" && WIFEXITED(child.wait_status) && WEXITSTATUS(child.wait_status) == 0;
      if (normal_sim_end) continue;
      std::fprintf(stderr, "daisy: %s (pid %d) died: %s; last lines of its log:\n%s", child.name.c_str(), child.pid,
                   child.ended.c_str(), tailOf(child.log_path, 8).c_str());
      exit_code = 1;
    }
  };

  try {
    for (const ProcessSpec& spec : plan.services) {
      std::fprintf(stderr, "  start %s\n", commandLine(spec).c_str());
      supervisor.start(spec);
      // Let each service join DDS before the next one starts (see kStartInterval).
      stop.waitFor(kStartInterval);
    }
    // Wait for every service's heartbeat (by pid), a death, a stop, or the timeout.
    const auto startup_deadline = Clock::now() + std::chrono::duration<double>(options.startup_timeout_s);
    std::set<std::uint32_t> expected;
    for (const ChildState& child : supervisor.children()) expected.insert(static_cast<std::uint32_t>(child.pid));
    while (!stop.requested() && Clock::now() < startup_deadline) {
      const auto ended = supervisor.poll();
      reportDeaths(ended);
      std::set<std::uint32_t> seen;
      for (std::uint32_t pid : recorder.heartbeatPids()) seen.insert(pid);
      std::size_t missing = 0;
      for (std::uint32_t pid : expected) missing += seen.count(pid) ? 0 : 1;
      if (missing == 0) break;
      stop.waitFor(std::chrono::milliseconds(50));
    }
    {
      std::set<std::uint32_t> seen;
      for (std::uint32_t pid : recorder.heartbeatPids()) seen.insert(pid);
      for (const ChildState& child : supervisor.children())
        if (child.running && !seen.count(static_cast<std::uint32_t>(child.pid)))
          std::fprintf(stderr, "daisy: no heartbeat from %s within %.1f s; starting the simulator anyway\n",
                       child.name.c_str(), options.startup_timeout_s);
    }

    if (!stop.requested()) {
      const std::int64_t epoch_ns = runtime::nowNs() + kEpochLeadNs;
      info.epoch_ns = epoch_ns;
      setSimEpoch(plan.sim, epoch_ns);
      recorder_ptr->setInfo(info);
      std::fprintf(stderr, "  start %s\n", commandLine(plan.sim).c_str());
      supervisor.start(plan.sim);
    }

    const double sim_seconds = (options.duration_s ? *options.duration_s : scenarioEnd(scenario)) / options.rate;
    const auto hard_deadline = Clock::now() + std::chrono::duration<double>(sim_seconds + 60.0);
    auto next_progress = Clock::now() + std::chrono::seconds(5);
    std::optional<Clock::time_point> drain_until;
    while (!stop.requested()) {
      const auto ended = supervisor.poll();
      reportDeaths(ended);
      for (std::size_t i : ended) {
        const ChildState& child = supervisor.children()[i];
        if (child.name == "sim") {
          if (exit_code == 0 && !(WIFEXITED(child.wait_status) && WEXITSTATUS(child.wait_status) == 0)) exit_code = 1;
          drain_until = Clock::now() + kDrain;
        }
      }
      if (drain_until && Clock::now() >= *drain_until) break;
      if (!supervisor.anyRunning()) break;
      if (Clock::now() >= hard_deadline) {
        std::fprintf(stderr, "daisy: the simulator did not end within %.0f s; stopping\n", sim_seconds + 60.0);
        break;
      }
      if (Clock::now() >= next_progress) {
        next_progress += std::chrono::seconds(5);
        const double t = static_cast<double>(runtime::nowNs() - info.epoch_ns) * 1e-9 * options.rate;
        std::fprintf(stderr, "daisy: t = %5.1f s, %zu poses received\n", std::max(0.0, t), recorder.poseCount());
      }
      stop.waitFor(std::chrono::milliseconds(100));
    }
    interrupted = stop.requested();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "daisy: %s\n", e.what());
    exit_code = 1;
  }

  if (interrupted) std::fprintf(stderr, "daisy: interrupted; stopping every service\n");
  supervisor.stopAll(std::chrono::milliseconds(2000));
  reportDeaths({});  // deaths were reported as they happened

  std::vector<ServiceRecord> services;
  for (const ChildState& child : supervisor.children()) {
    ServiceRecord record;
    record.name = child.name;
    record.pid = child.pid;
    record.ended = child.ended;
    const bool normal_sim_end = child.name == "sim" && WIFEXITED(child.wait_status) && WEXITSTATUS(child.wait_status) == 0;
    record.died = !child.stop_requested && !normal_sim_end;
    services.push_back(record);
  }
  recorder.setServices(services);
  // Stop receiving before building the report.
  monitor.reset();

  // The simulator's own truth first (a commanded drone has no other), the scenario's trajectories else.
  const VehicleTruthFn from_scenario = scenarioTruth(scenario);
  const bool written = reportRun(
      recorder,
      [&](const std::string& vehicle, double t_s) {
        if (auto recorded = recorder.recordedTruth(vehicle, t_s)) return recorded;
        for (const scenario::Vehicle& v : scenario.vehicles)
          if (v.id == vehicle && v.commanded) return std::optional<geometry::Pose>{};  // only the simulator knows
        return from_scenario(vehicle, t_s);
      },
      options.report_path, "daisy demo");
  if (!written && exit_code == 0) exit_code = 1;
  const bool keep = exit_code != 0 || !options.run_dir.empty();
  if (keep && temporary_run_dir) std::fprintf(stderr, "daisy: logs kept in %s/logs\n", run_dir.c_str());
  cleanup(keep);
  if (interrupted && exit_code == 0) exit_code = 128 + (stop.signalNumber() ? stop.signalNumber() : SIGINT);
  return exit_code;
}

}  // namespace daisy::tools
