// daisy-fusion as a real process on loopback (DDS domain 140): poses from features of the surveyed
// target, drops counted by reason in the heartbeat, the map file written and reloaded after kill -9,
// bad options end it with one line.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <mutex>
#include <thread>

#include "fusion_test_support.hpp"
#include "runtime/pose_message.hpp"
#include "mapping/map_file.hpp"
#include "runtime/service.hpp"
#include "transport/child_process.hpp"
#include "transport/participant.hpp"

namespace daisy::services::fusion {
namespace {

using namespace std::chrono_literals;
using transport::testing::ChildProcess;
using transport::testing::TempDir;

constexpr std::uint32_t kDomain = 140;  // the fusion node tests use 140-159

std::vector<std::string> fusionArgs(const std::string& map_file) {
  return {DAISY_FUSION, "--scenario", testing::scenarioPath("greenhouse-aisle.json"), "--vehicle", "wmr1",
          "--loopback", "--domain", std::to_string(kDomain), "--dds", "fastdds", "--heartbeat-period", "0.25",
          "--map-file", map_file};
}

std::size_t lineCount(const std::string& text) { return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')); }

TEST(FusionNode, BadOptionsEndItWithOneLine) {
  TempDir dir;
  for (const auto& extra : std::vector<std::vector<std::string>>{{"--vehicle", "nobody"}, {"--estimator", "magic"}}) {
    auto args = fusionArgs((dir.path() / "m.json").string());
    args.insert(args.end(), extra.begin(), extra.end());
    ChildProcess child(args, dir.path(), "bad");
    const auto code = child.wait(10s);
    ASSERT_TRUE(code.has_value());
    EXPECT_NE(*code, 0);
    EXPECT_EQ(lineCount(child.errors()), 1u) << child.errors();
    EXPECT_EQ(child.errors().rfind("daisy-fusion: ", 0), 0u) << child.errors();
  }
}

TEST(FusionNode, ADamagedMapFileIsSetAsideAndTheServiceStarts) {
  TempDir dir;
  const auto broken_path = dir.path() / "broken.json";
  std::ofstream(broken_path) << "{\"format\": \"daisy-target-map/1\", \"targets\": [{}]}";
  ChildProcess broken(fusionArgs(broken_path.string()), dir.path(), "broken");
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (broken.errors().find("map file not loaded: ") == std::string::npos && broken.running() &&
         std::chrono::steady_clock::now() < deadline)
    broken.wait(100ms);
  std::this_thread::sleep_for(1s);
  EXPECT_FALSE(broken.wait(0ms).has_value()) << "it runs: " << broken.errors();
  EXPECT_NE(broken.errors().find("broken.json: targets[0].id: missing; set aside as "), std::string::npos)
      << broken.errors();
  int aside = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path()))
    aside += entry.path().filename().string().rfind("broken.json.damaged-", 0) == 0;
  EXPECT_EQ(aside, 1);
  // The service saves its map from the site in its place.
  const auto saved = mapping::loadMapFile(broken_path.string());
  EXPECT_TRUE(saved.ok) << saved.error;
  broken.terminate();
  EXPECT_EQ(broken.wait(5s), 0) << broken.errors();
}

struct Received {
  std::mutex mutex;
  std::vector<msg::VehiclePose> poses;
  std::vector<double> latency_ms;  ///< arrival (wall clock) minus stamp of primary poses
  std::map<std::uint64_t, msg::TargetEstimate> targets;
  std::map<std::string, std::uint64_t> counters;
  std::uint32_t fusion_pid = 0;
};

TEST(FusionNode, LocalizesCountsDropsAndKeepsItsMapOverKill9) {
  TempDir dir;
  const std::string map_file = (dir.path() / "wmr1.json").string();
  const auto site = testing::loadOrDie("greenhouse-aisle.json");
  const auto& vehicle = site.vehicles.at(0);

  auto child = std::make_unique<ChildProcess>(fusionArgs(map_file), dir.path(), "fusion");
  transport::Participant participant(transport::ParticipantOptions::loopback(transport::Backend::kFastDds, kDomain));
  auto info_writer = participant.createWriter<msg::CameraInfo>(transport::topics::kCameraInfo);
  auto features_writer = participant.createWriter<msg::FrameFeatures>(transport::topics::kFeatures);
  auto homography_writer = participant.createWriter<msg::HomographyEstimate>(transport::topics::kHomography);
  Received received;
  auto pose_reader = participant.createReader<msg::VehiclePose>(transport::topics::kVehiclePose,
      [&](transport::Sample<msg::VehiclePose>&& s) {
        std::lock_guard<std::mutex> lock(received.mutex);
        if (!s.info.valid_data) return;
        received.poses.push_back(s.data);
        if (s.data.source_id == runtime::stableId("fusion/wmr1"))
          received.latency_ms.push_back(static_cast<double>(runtime::nowNs() - s.data.stamp_ns) * 1e-6);
      });
  auto map_reader = participant.createReader<msg::TargetEstimate>(transport::topics::kMapTargets,
      [&](transport::Sample<msg::TargetEstimate>&& s) {
        std::lock_guard<std::mutex> lock(received.mutex);
        if (s.info.valid_data) received.targets[s.data.target_id] = s.data;
      });
  auto heartbeat_reader = participant.createReader<msg::Heartbeat>(transport::topics::kHeartbeat,
      [&](transport::Sample<msg::Heartbeat>&& s) {
        if (!s.info.valid_data || s.data.service_name.find("fusion") == std::string::npos) return;
        std::lock_guard<std::mutex> lock(received.mutex);
        received.fusion_pid = s.data.pid;
        for (const auto& c : s.data.counters) received.counters[c.name] = c.value;
      });
  ASSERT_TRUE(features_writer.waitForReaders(1, 20s)) << child->errors();
  for (const auto& c : vehicle.cameras) info_writer.write(runtime::toMessage(testing::cameraInfo(vehicle, c), 1));
  std::this_thread::sleep_for(500ms);

  // 3 s of the aisle run at 30 Hz, stamped with the wall clock: the robot sees a00 and chains a01.
  const std::int64_t epoch = runtime::nowNs();
  for (int k = 0; k < 90; ++k) {
    const double t = k / 30.0;
    const std::int64_t stamp = epoch + static_cast<std::int64_t>(t * 1e9);
    while (runtime::nowNs() < stamp) std::this_thread::sleep_for(1ms);
    for (const auto& c : vehicle.cameras) features_writer.write(testing::exactFeatureMessage(site, vehicle, c, t, stamp));
  }
  std::this_thread::sleep_for(300ms);
  // Faults: a stale frame, a homography of an unknown target and one of an unknown camera.
  features_writer.write(testing::exactFeatureMessage(site, vehicle, vehicle.cameras[0], 0.5, epoch + 500'000'000));
  msg::HomographyEstimate h;
  h.vehicle_id = runtime::stableId("wmr1");
  h.camera_id = runtime::stableId(vehicle.cameras[0].id);
  h.target_id = runtime::targetKey("apriltag36h11", 500);
  h.stamp_ns = runtime::nowNs();
  homography_writer.write(h);
  h.target_id = runtime::targetKey("apriltag36h11", 0);
  h.camera_id = runtime::stableId("no-such-camera");
  homography_writer.write(h);
  std::this_thread::sleep_for(1s);
  {
    std::lock_guard<std::mutex> lock(received.mutex);
    int primary = 0;
    double worst = 0;
    for (const auto& p : received.poses) {
      if (p.source_id != runtime::stableId("fusion/wmr1")) continue;
      ++primary;
      const double t = static_cast<double>(p.stamp_ns - epoch) * 1e-9;
      worst = std::max(worst, (runtime::toPose(p.T_G_V).translation() - scenario::vehiclePoseAt(vehicle, t).translation()).norm());
    }
    EXPECT_GE(primary, 80) << child->errors();
    // Features to pose through DDS and the fusion process alone (no camera, feature or homography
    // service; the instant is complete when both cameras' features are in).
    auto sorted = received.latency_ms;
    std::sort(sorted.begin(), sorted.end());
    if (!sorted.empty()) {
      std::printf("features -> pose latency over %zu poses: p50 %.2f ms, p99 %.2f ms; %zu heartbeat counters\n",
                  sorted.size(), sorted[sorted.size() / 2], sorted[sorted.size() * 99 / 100], received.counters.size());
    }
    EXPECT_LT(received.counters.size(), 64u);  // the heartbeat carries at most 64
    EXPECT_LT(worst, 0.005);
    EXPECT_GE(received.counters["dropped.stale"], 1u);
    EXPECT_GE(received.counters["dropped.unknown_target"], 1u);
    EXPECT_GE(received.counters["dropped.unknown_camera"], 1u);
    const auto a01 = received.targets.find(runtime::targetKey("apriltag36h11", 1));
    ASSERT_NE(a01, received.targets.end());
    EXPECT_EQ(a01->second.status, msg::TargetStatus::kCalibrated);
    EXPECT_EQ(received.targets.at(runtime::targetKey("apriltag36h11", 0)).status, msg::TargetStatus::kSurveyed);
  }
  // kill -9: the map file on disk is complete and holds a01 as calibrated.
  ::kill(static_cast<pid_t>(received.fusion_pid), SIGKILL);
  child->wait(5s);
  const auto saved = mapping::loadMapFile(map_file);
  ASSERT_TRUE(saved.ok) << saved.error;
  const auto* a01 = saved.map.find(runtime::targetKey("apriltag36h11", 1));
  ASSERT_NE(a01, nullptr);
  EXPECT_EQ(a01->status, mapping::TargetStatus::kCalibrated);
  const int observations_before = a01->observation_count;

  // Restarted, it publishes what it knew at once.
  {
    std::lock_guard<std::mutex> lock(received.mutex);
    received.targets.clear();
  }
  child = std::make_unique<ChildProcess>(fusionArgs(map_file), dir.path(), "fusion2");
  const auto deadline = std::chrono::steady_clock::now() + 15s;
  bool republished = false;
  while (!republished && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(100ms);
    std::lock_guard<std::mutex> lock(received.mutex);
    const auto it = received.targets.find(runtime::targetKey("apriltag36h11", 1));
    republished = it != received.targets.end() && it->second.status == msg::TargetStatus::kCalibrated &&
                  static_cast<int>(it->second.observation_count) == observations_before;
  }
  EXPECT_TRUE(republished) << child->errors();
  child->terminate();
  EXPECT_EQ(child->wait(3s), 0) << child->errors();
}

}  // namespace
}  // namespace daisy::services::fusion
