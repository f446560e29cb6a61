#include "launch_plan.hpp"

#include <algorithm>
#include <unistd.h>

namespace daisy::tools {
namespace {

std::string logName(std::string instance) {
  std::replace(instance.begin(), instance.end(), '/', '_');
  return instance + ".log";
}

ProcessSpec serviceSpec(const std::string& service, const std::string& instance, const std::string& scenario_path,
                        const DemoOptions& options, std::uint32_t domain, const std::string& run_dir) {
  ProcessSpec spec;
  spec.name = instance;
  spec.executable = options.bin_dir + "/daisy-" + service;
  spec.args = {"--scenario", scenario_path, "--dds", backendFor(service, options.dds), "--domain",
               std::to_string(domain), "--loopback", "--instance", instance, "--log-level", options.log_level};
  spec.log_path = run_dir + "/logs/" + logName(instance);
  return spec;
}

}  // namespace

std::string backendFor(const std::string& service, const std::string& dds) {
  if (dds != "mixed") return dds;
  return service == "camera" || service == "feature" ? "cyclonedds" : "fastdds";
}

LaunchPlan buildLaunchPlan(const scenario::Scenario& scenario, const std::string& scenario_path,
                           const DemoOptions& options, std::uint32_t domain, const std::string& run_dir) {
  LaunchPlan plan;
  for (const scenario::Vehicle& vehicle : scenario.vehicles) {
    for (const scenario::Camera& camera : vehicle.cameras) {
      ProcessSpec spec = serviceSpec("camera", "camera/" + camera.id, scenario_path, options, domain, run_dir);
      spec.args.insert(spec.args.end(), {"--camera", camera.id, "--source", "synthetic"});
      plan.services.push_back(std::move(spec));
    }
  }
  for (const scenario::Vehicle& vehicle : scenario.vehicles) {
    for (const scenario::Camera& camera : vehicle.cameras) {
      ProcessSpec spec = serviceSpec("feature", "feature/" + camera.id, scenario_path, options, domain, run_dir);
      spec.args.insert(spec.args.end(), {"--camera", camera.id});
      plan.services.push_back(std::move(spec));
    }
  }
  // Homography and fusion per vehicle with cameras; a mothership's homography service reads the goal.
  const auto carries_drones = [&](const scenario::Vehicle& vehicle) {
    if (vehicle.kind != scenario::VehicleKind::kAir) return false;
    return std::any_of(scenario.targets.begin(), scenario.targets.end(), [&](const scenario::Target& t) {
      return t.mounted() && t.mounted_on != vehicle.id;
    });
  };
  for (const scenario::Vehicle& vehicle : scenario.vehicles) {
    if (vehicle.cameras.empty()) continue;
    ProcessSpec spec = serviceSpec("homography", "homography/" + vehicle.id, scenario_path, options, domain, run_dir);
    spec.args.insert(spec.args.end(), {"--vehicle", vehicle.id});
    if (carries_drones(vehicle) && !options.goal_path.empty()) spec.args.insert(spec.args.end(), {"--goal", options.goal_path});
    plan.services.push_back(std::move(spec));
  }
  for (const scenario::Vehicle& vehicle : scenario.vehicles) {
    if (vehicle.cameras.empty()) continue;
    ProcessSpec spec = serviceSpec("fusion", "fusion/" + vehicle.id, scenario_path, options, domain, run_dir);
    spec.args.insert(spec.args.end(), {"--vehicle", vehicle.id, "--estimator", options.estimator, "--map-file",
                                       run_dir + "/maps/" + vehicle.id + ".json"});
    plan.services.push_back(std::move(spec));
  }
  if (std::any_of(scenario.vehicles.begin(), scenario.vehicles.end(), [](const scenario::Vehicle& v) { return v.commanded; }))
    plan.services.push_back(serviceSpec("servo", "servo", scenario_path, options, domain, run_dir));
  plan.sim = serviceSpec("sim", "sim", scenario_path, options, domain, run_dir);
  plan.sim.args.insert(plan.sim.args.end(), {"--rate", std::to_string(options.rate), "--on-end", "exit"});
  if (options.duration_s) plan.sim.args.insert(plan.sim.args.end(), {"--duration", std::to_string(*options.duration_s)});
  return plan;
}

void setSimEpoch(ProcessSpec& sim, std::int64_t epoch_ns) {
  auto it = std::find(sim.args.begin(), sim.args.end(), "--epoch-ns");
  if (it != sim.args.end() && it + 1 != sim.args.end()) {
    *(it + 1) = std::to_string(epoch_ns);
    return;
  }
  sim.args.insert(sim.args.end(), {"--epoch-ns", std::to_string(epoch_ns)});
}

std::vector<std::string> missingExecutables(const LaunchPlan& plan) {
  std::vector<std::string> missing;
  auto check = [&](const ProcessSpec& spec) {
    if (::access(spec.executable.c_str(), X_OK) != 0 &&
        std::find(missing.begin(), missing.end(), spec.executable) == missing.end())
      missing.push_back(spec.executable);
  };
  for (const ProcessSpec& spec : plan.services) check(spec);
  check(plan.sim);
  return missing;
}

}  // namespace daisy::tools
