// daisy-homography as a process on loopback DDS, fed by this test: camera info, features of exact
// corners from the scenario's truth, map targets; checks the published homographies, the drop counts in
// its heartbeat and a clean stop on SIGTERM. Fast DDS, Cyclone DDS, and the two mixed.
// DDS domains 121-123.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <thread>
#include <vector>

#include "child_process.hpp"
#include "geometry/homography.hpp"
#include "homography/homography_core.hpp"
#include "homography_test_support.hpp"
#include "runtime/ids.hpp"
#include "runtime/pose_message.hpp"
#include "scenario/loader.hpp"
#include "scenario/truth.hpp"
#include "transport/participant.hpp"

namespace daisy::services::homography {
namespace {

using namespace std::chrono_literals;
using transport::testing::ChildProcess;
using transport::testing::TempDir;

constexpr const char* kScenario = R"({
  "name": "homography-process-test",
  "targets": [
    {"id": "ref0", "family": "apriltag36h11", "code": 0, "size_m": 0.30,
     "pose": {"position": [0.0, 0.0, 2.5], "quaternion_wxyz": [0, 1, 0, 0]}, "surveyed": true},
    {"id": "t1", "family": "apriltag36h11", "code": 1, "size_m": 0.30,
     "pose": {"position": [0.6, 0.1, 2.5], "quaternion_wxyz": [0, 1, 0, 0]}, "surveyed": false}
  ],
  "vehicles": [
    {"id": "wmr1", "kind": "ground",
     "cameras": [
       {"id": "wmr1-fwd", "rate_hz": 30,
        "intrinsics": {"width": 640, "height": 480, "fx": 600, "fy": 600, "cx": 320, "cy": 240,
                       "distortion": [0, 0, 0, 0, 0]},
        "T_V_C": {"position": [0.15, 0, 0.5], "quaternion_wxyz": [0.6830127, -0.1830127, 0.1830127, -0.6830127]}}],
     "trajectory": [{"t": 0.0, "position": [-1.0, 0, 0], "yaw_deg": 0},
                    {"t": 10.0, "position": [1.0, 0.1, 0], "yaw_deg": 10}]},
    {"id": "wmr2", "kind": "ground",
     "cameras": [
       {"id": "wmr2-fwd", "rate_hz": 30,
        "intrinsics": {"width": 640, "height": 480, "fx": 600, "fy": 600, "cx": 320, "cy": 240,
                       "distortion": [0, 0, 0, 0, 0]},
        "T_V_C": {"position": [0.15, 0, 0.5], "quaternion_wxyz": [0.7071068, 0, 0, -0.7071068]}}],
     "trajectory": [{"t": 0.0, "position": [0, 0, 0], "yaw_deg": 0}]}
  ],
  "noise": {"intensity_sigma": 0.0, "blur_sigma_px": 0.0, "seed": 1}
})";

struct Backends {
  transport::Backend service;
  transport::Backend test;
  std::uint32_t domain;
  const char* name;
};

class HomographyProcess : public ::testing::TestWithParam<Backends> {};

/// Heartbeat counters of the service by name, from the newest heartbeat that has `name` >= `at_least`.
std::uint64_t counterOf(const msg::Heartbeat& hb, const std::string& name) {
  for (const auto& c : hb.counters)
    if (c.name == name) return c.value;
  return 0;
}

TEST_P(HomographyProcess, PublishesHomographiesCountsDropsAndStopsCleanly) {
  const Backends backends = GetParam();
  TempDir dir;
  const auto scenario_path = dir.path() / "site.json";
  std::ofstream(scenario_path) << kScenario;
  const auto loaded = scenario::parseScenario(kScenario, "site.json");
  ASSERT_TRUE(loaded.ok()) << loaded.message();
  const scenario::Scenario& site = *loaded.scenario;
  const scenario::Vehicle& vehicle = site.vehicles[0];
  const scenario::Camera& camera = vehicle.cameras[0];

  ChildProcess service({DAISY_HOMOGRAPHY_BIN, "--vehicle", "wmr1", "--scenario", scenario_path.string(),
                        "--loopback", "--domain", std::to_string(backends.domain), "--dds",
                        std::string(transport::backendName(backends.service)), "--heartbeat-period", "0.2"},
                       dir.path(), "homography");
  ASSERT_TRUE(service.started());

  transport::Participant participant(transport::ParticipantOptions::loopback(backends.test, backends.domain));
  auto info_writer = participant.createWriter<msg::CameraInfo>(transport::topics::kCameraInfo);
  auto features_writer = participant.createWriter<msg::FrameFeatures>(transport::topics::kFeatures);
  auto target_writer = participant.createWriter<msg::TargetEstimate>(transport::topics::kMapTargets);
  auto homography_reader = participant.createReader<msg::HomographyEstimate>(
      transport::topics::kHomography, {}, transport::defaultQos<msg::HomographyEstimate>(), 4096);
  auto heartbeat_reader = participant.createReader<msg::Heartbeat>(transport::topics::kHeartbeat);
  ASSERT_TRUE(features_writer.waitForReaders(1, 20s)) << service.errors();
  ASSERT_TRUE(homography_reader.waitForWriters(1, 20s)) << service.errors();

  const std::uint64_t vehicle_id = runtime::stableId("wmr1"), camera_id = runtime::stableId("wmr1-fwd");
  msg::CameraInfo info;
  info.camera_id = camera_id;
  info.vehicle_id = vehicle_id;
  info.camera_name = camera.id;
  info.stamp_ns = 1;
  info.width_px = 640;
  info.height_px = 480;
  info.fx_px = camera.intrinsics.fx;
  info.fy_px = camera.intrinsics.fy;
  info.cx_px = camera.intrinsics.cx;
  info.cy_px = camera.intrinsics.cy;
  info.T_V_C = runtime::toMessage(camera.T_V_C);
  ASSERT_TRUE(info_writer.write(info));

  const std::int64_t epoch_ns = 1'700'000'000'000'000'000;
  auto stampOf = [&](double t_s) { return epoch_ns + static_cast<std::int64_t>(std::llround(t_s * 1e9)); };
  auto observation = [&](std::size_t target_index, double t_s) {
    const auto seen = scenario::projectTarget(camera.intrinsics, scenario::cameraPoseAt(vehicle, camera, t_s),
                                              site.targets[target_index], target_index);
    EXPECT_TRUE(seen.in_front && seen.facing);
    msg::TargetObservation o;
    o.family = "apriltag36h11";
    o.code = static_cast<std::uint32_t>(site.targets[target_index].code);
    o.target_id = runtime::targetKey(o.family, o.code);
    for (std::size_t i = 0; i < 4; ++i) {
      o.corners_px[2 * i] = seen.corners_px[i].x();
      o.corners_px[2 * i + 1] = seen.corners_px[i].y();
      o.corner_covariance_px2[4 * i] = o.corner_covariance_px2[4 * i + 3] = 0.01;
    }
    return o;
  };
  auto features = [&](double t_s, std::vector<msg::TargetObservation> targets) {
    msg::FrameFeatures f;
    f.camera_id = camera_id;
    f.vehicle_id = vehicle_id;
    f.stamp_ns = stampOf(t_s);
    f.sequence_number = static_cast<std::uint64_t>(t_s * 30);
    f.targets = std::move(targets);
    return f;
  };
  auto unknown = observation(0, 1.0);
  unknown.code = 77;
  unknown.target_id = runtime::targetKey("apriltag36h11", 77);

  // Until the service has the camera info (another topic, no ordering), frames are dropped as from an
  // unknown camera: send until a frame's homographies come back.
  std::vector<msg::HomographyEstimate> first;
  double t = 1.0;
  for (int attempt = 0; attempt < 100 && first.empty(); ++attempt, t += 0.01) {
    ASSERT_TRUE(features_writer.write(features(t, {observation(0, t), observation(1, t), unknown})));
    const auto deadline = std::chrono::steady_clock::now() + 200ms;
    while (first.empty() && std::chrono::steady_clock::now() < deadline) {
      if (homography_reader.waitForSample(20ms))
        for (auto& s : homography_reader.take()) first.push_back(std::move(s.data));
    }
  }
  ASSERT_FALSE(first.empty()) << service.errors();
  std::this_thread::sleep_for(300ms);
  for (auto& s : homography_reader.take()) first.push_back(std::move(s.data));
  const std::int64_t stamp = first.front().stamp_ns;
  std::vector<msg::HomographyEstimate> of_frame;
  for (const auto& e : first)
    if (e.stamp_ns == stamp) of_frame.push_back(e);
  ASSERT_EQ(of_frame.size(), 2u) << "one estimate per site target seen, none for the unknown tag";
  const double t_frame = static_cast<double>(stamp - epoch_ns) * 1e-9;
  const Pose T_G_C = scenario::cameraPoseAt(vehicle, camera, t_frame);
  for (const auto& e : of_frame) {
    EXPECT_EQ(e.camera_id, camera_id);
    EXPECT_EQ(e.vehicle_id, vehicle_id);
    if (e.target_id == runtime::targetKey("apriltag36h11", 0)) {
      ASSERT_GE(e.chosen_index, 0) << e.choice_reason;
      const Pose T_G_C_est =
          site.targets[0].T_G_T * testing::cameraInTarget(e, static_cast<std::size_t>(e.chosen_index));
      EXPECT_LT((T_G_C_est.translation() - T_G_C.translation()).norm(), 1e-8);
    } else {
      EXPECT_EQ(e.target_id, runtime::targetKey("apriltag36h11", 1));
      EXPECT_EQ(e.chosen_index, -1);
      EXPECT_EQ(e.choice_reason, "target not calibrated");
    }
  }

  // t1 calibrated on the map (with its true pose): now it localizes the camera too.
  msg::TargetEstimate calibrated;
  calibrated.target_id = runtime::targetKey("apriltag36h11", 1);
  calibrated.source_id = 42;
  calibrated.target_name = "t1";
  calibrated.family = "apriltag36h11";
  calibrated.code = 1;
  calibrated.size_m = 0.3;
  calibrated.stamp_ns = stampOf(t);
  calibrated.T_G_T = runtime::toMessage(site.targets[1].T_G_T);
  calibrated.status = msg::TargetStatus::kCalibrated;
  calibrated.revision = 1;
  ASSERT_TRUE(target_writer.write(calibrated));
  bool localized_by_t1 = false;
  std::vector<double> latency_ms;
  for (int attempt = 0; attempt < 60; ++attempt) {
    t += 0.02;
    const auto sent = std::chrono::steady_clock::now();
    ASSERT_TRUE(features_writer.write(features(t, {observation(0, t), observation(1, t)})));
    int received = 0;
    const auto deadline = sent + 500ms;
    while (received < 2 && std::chrono::steady_clock::now() < deadline) {
      if (!homography_reader.waitForSample(20ms)) continue;
      for (auto& s : homography_reader.take()) {
        if (s.data.stamp_ns != stampOf(t)) continue;
        ++received;
        if (s.data.target_id == calibrated.target_id && s.data.chosen_index >= 0) {
          const Pose T_est =
              site.targets[1].T_G_T * testing::cameraInTarget(s.data, static_cast<std::size_t>(s.data.chosen_index));
          EXPECT_LT((T_est.translation() - scenario::cameraPoseAt(vehicle, camera, t).translation()).norm(),
                    1e-8);
          localized_by_t1 = true;
        }
      }
    }
    if (received == 2)
      latency_ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - sent).count());
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_TRUE(localized_by_t1);
  ASSERT_FALSE(latency_ms.empty());
  std::sort(latency_ms.begin(), latency_ms.end());
  std::printf("[%s] features -> both homographies: p50 %.2f ms, max %.2f ms over %zu frames\n", backends.name,
              latency_ms[latency_ms.size() / 2], latency_ms.back(), latency_ms.size());

  // Bad input: degenerate corners (published with a status), NaN corners (dropped by the transport),
  // another vehicle's frame (ignored), an unknown camera (dropped).
  auto collinear = observation(0, t);
  collinear.corners_px = {100, 100, 200, 100, 300, 100, 150, 200};
  t += 0.02;
  ASSERT_TRUE(features_writer.write(features(t, {collinear})));
  const std::int64_t degenerate_stamp = stampOf(t);
  auto nan_frame = features(t + 0.01, {observation(0, t)});
  nan_frame.targets[0].corners_px[3] = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(features_writer.write(nan_frame));
  auto other_vehicle = features(t + 0.02, {observation(0, t)});
  other_vehicle.vehicle_id = runtime::stableId("wmr2");
  other_vehicle.camera_id = runtime::stableId("wmr2-fwd");
  ASSERT_TRUE(features_writer.write(other_vehicle));
  auto unknown_camera = features(t + 0.03, {observation(0, t)});
  unknown_camera.camera_id = runtime::stableId("wmr1-nothing");
  ASSERT_TRUE(features_writer.write(unknown_camera));

  bool degenerate_seen = false;
  const auto deadline = std::chrono::steady_clock::now() + 3s;
  while (!degenerate_seen && std::chrono::steady_clock::now() < deadline) {
    if (!homography_reader.waitForSample(20ms)) continue;
    for (auto& s : homography_reader.take()) {
      EXPECT_NE(s.data.vehicle_id, runtime::stableId("wmr2"));
      if (s.data.stamp_ns != degenerate_stamp) continue;
      degenerate_seen = true;
      EXPECT_EQ(s.data.chosen_index, -1);
      EXPECT_EQ(s.data.choice_reason, std::string("degenerate corners: ") +
                                          geometry::toString(geometry::HomographyStatus::kCollinearPoints));
    }
  }
  EXPECT_TRUE(degenerate_seen);

  // The heartbeat counts all of it.
  msg::Heartbeat last;
  const auto hb_deadline = std::chrono::steady_clock::now() + 10s;
  bool counted = false;
  while (!counted && std::chrono::steady_clock::now() < hb_deadline) {
    if (!heartbeat_reader.waitForSample(100ms)) continue;
    for (auto& s : heartbeat_reader.take()) {
      if (s.data.service_name != "homography") continue;
      last = s.data;
      counted = counterOf(last, "dropped.unknown_target") >= 1 &&
                counterOf(last, "dropped.features.non_finite") >= 1 &&
                counterOf(last, "ignored.other_vehicle") >= 1 &&
                counterOf(last, "dropped.unknown_camera") >= 1 && counterOf(last, "estimates.degenerate_corners") >= 1;
    }
  }
  std::string counters;
  for (const auto& c : last.counters) counters += c.name + "=" + std::to_string(c.value) + " ";
  EXPECT_TRUE(counted) << counters;
  EXPECT_EQ(last.state, msg::ServiceState::kRunning);
  EXPECT_GE(counterOf(last, "published.homographies"), 120u) << counters;
  EXPECT_EQ(counterOf(last, "accepted.camera_info"), 1u) << counters;
  EXPECT_EQ(counterOf(last, "accepted.map_targets"), 1u) << counters;

  const auto stop_start = std::chrono::steady_clock::now();
  service.terminate();
  const auto code = service.wait(5s);
  const double stop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - stop_start).count();
  ASSERT_TRUE(code.has_value()) << "did not stop within 5 s of SIGTERM: " << service.errors();
  EXPECT_EQ(*code, 0) << service.errors();
  EXPECT_LT(stop_s, 1.0);
  std::printf("[%s] stopped %.3f s after SIGTERM\n", backends.name, stop_s);
}

INSTANTIATE_TEST_SUITE_P(
    Backends, HomographyProcess,
    ::testing::Values(Backends{transport::Backend::kFastDds, transport::Backend::kFastDds, 121, "fastdds"},
                      Backends{transport::Backend::kCycloneDds, transport::Backend::kCycloneDds, 122,
                               "cyclonedds"},
                      Backends{transport::Backend::kFastDds, transport::Backend::kCycloneDds, 123, "mixed"}),
    [](const ::testing::TestParamInfo<Backends>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace daisy::services::homography
