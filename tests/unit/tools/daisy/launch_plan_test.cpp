#include "launch_plan.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "scenario/loader.hpp"

namespace daisy::tools {
namespace {

std::string argAfter(const ProcessSpec& spec, const std::string& flag) {
  const auto it = std::find(spec.args.begin(), spec.args.end(), flag);
  return it == spec.args.end() || it + 1 == spec.args.end() ? "<none>" : *(it + 1);
}

bool hasFlag(const ProcessSpec& spec, const std::string& flag) {
  return std::find(spec.args.begin(), spec.args.end(), flag) != spec.args.end();
}

scenario::Scenario fleet() {
  const auto loaded = scenario::loadScenario(std::string(DAISY_SCENARIO_DIR) + "/greenhouse-fleet.json");
  EXPECT_TRUE(loaded.ok()) << loaded.message();
  return *loaded.scenario;
}

TEST(LaunchPlan, OneCameraAndFeaturePerCameraOneHomographyAndFusionPerVehicle) {
  DemoOptions options;
  options.bin_dir = "/b";
  options.estimator = "seed";
  const LaunchPlan plan = buildLaunchPlan(fleet(), "/s/fleet.json", options, 77, "/run");
  ASSERT_EQ(plan.services.size(), 6u + 6u + 3u + 3u);
  EXPECT_EQ(plan.services[0].name, "camera/wmr1-fwd");
  EXPECT_EQ(plan.services[0].executable, "/b/daisy-camera");
  EXPECT_EQ(argAfter(plan.services[0], "--source"), "synthetic");
  EXPECT_EQ(argAfter(plan.services[0], "--camera"), "wmr1-fwd");
  EXPECT_EQ(plan.services[6].name, "feature/wmr1-fwd");
  EXPECT_EQ(plan.services[12].name, "homography/wmr1");
  EXPECT_EQ(argAfter(plan.services[12], "--vehicle"), "wmr1");
  const ProcessSpec& fusion = plan.services[17];
  EXPECT_EQ(fusion.name, "fusion/wmr3");
  EXPECT_EQ(argAfter(fusion, "--estimator"), "seed");
  EXPECT_EQ(argAfter(fusion, "--map-file"), "/run/maps/wmr3.json");
  EXPECT_EQ(fusion.log_path, "/run/logs/fusion_wmr3.log");
  for (const ProcessSpec& spec : plan.services) {
    EXPECT_EQ(argAfter(spec, "--domain"), "77") << spec.name;
    EXPECT_EQ(argAfter(spec, "--scenario"), "/s/fleet.json") << spec.name;
    EXPECT_EQ(argAfter(spec, "--instance"), spec.name);
    EXPECT_EQ(argAfter(spec, "--dds"), "fastdds") << spec.name;
    EXPECT_TRUE(hasFlag(spec, "--loopback")) << spec.name;
  }
  EXPECT_EQ(plan.sim.executable, "/b/daisy-sim");
  EXPECT_EQ(argAfter(plan.sim, "--on-end"), "exit");
  EXPECT_FALSE(hasFlag(plan.sim, "--duration"));
}

TEST(LaunchPlan, MixedRunsCameraAndFeatureOnCyclone) {
  DemoOptions options;
  options.bin_dir = "/b";
  options.dds = "mixed";
  options.duration_s = 5.0;
  const LaunchPlan plan = buildLaunchPlan(fleet(), "/s/fleet.json", options, 3, "/run");
  for (const ProcessSpec& spec : plan.services) {
    const bool cyclone = spec.name.rfind("camera/", 0) == 0 || spec.name.rfind("feature/", 0) == 0;
    EXPECT_EQ(argAfter(spec, "--dds"), cyclone ? "cyclonedds" : "fastdds") << spec.name;
  }
  EXPECT_EQ(argAfter(plan.sim, "--dds"), "fastdds");
  EXPECT_EQ(std::stod(argAfter(plan.sim, "--duration")), 5.0);
  EXPECT_EQ(backendFor("fusion", "cyclonedds"), "cyclonedds");
}

TEST(LaunchPlan, SimEpochIsSetOnce) {
  DemoOptions options;
  options.bin_dir = "/b";
  LaunchPlan plan = buildLaunchPlan(fleet(), "/s/fleet.json", options, 3, "/run");
  setSimEpoch(plan.sim, 123);
  setSimEpoch(plan.sim, 456);
  EXPECT_EQ(argAfter(plan.sim, "--epoch-ns"), "456");
  EXPECT_EQ(std::count(plan.sim.args.begin(), plan.sim.args.end(), "--epoch-ns"), 1);
}

TEST(LaunchPlan, ListsMissingExecutablesOnce) {
  DemoOptions options;
  options.bin_dir = "/nonexistent-bin";
  const LaunchPlan plan = buildLaunchPlan(fleet(), "/s/fleet.json", options, 3, "/run");
  const auto missing = missingExecutables(plan);
  ASSERT_EQ(missing.size(), 5u);
  EXPECT_EQ(missing[0], "/nonexistent-bin/daisy-camera");
  EXPECT_EQ(missing[4], "/nonexistent-bin/daisy-sim");
}

}  // namespace
}  // namespace daisy::tools
