// daisy-sim, daisy-camera and daisy-feature as real processes on loopback: FrameFeatures arrive with the
// codes of the targets the renderer drew, corners close to truth; SIGTERM ends each within 1 s with 0.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "runtime/ids.hpp"
#include "runtime/service.hpp"
#include "scenario/loader.hpp"
#include "scenario/truth.hpp"
#include "transport/child_process.hpp"
#include "transport/participant.hpp"

namespace daisy {
namespace {

using namespace std::chrono_literals;
using transport::testing::ChildProcess;
using transport::testing::TempDir;

// Helper A's range is 100-119 (the transport's receive-validation test uses it too, on other topics).
constexpr std::uint32_t kDomain = 119;

std::string scenarioPath() { return std::string(DAISY_SCENARIO_DIR) + "/greenhouse-aisle.json"; }

std::vector<std::string> common(std::vector<std::string> args, std::uint32_t domain = kDomain,
                                const std::string& dds = "fastdds") {
  const std::vector<std::string> extra = {"--loopback", "--domain", std::to_string(domain), "--dds", dds,
                                          "--heartbeat-period", "0.25"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

std::size_t lineCount(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

/// Runs a binary to its end (at most 10 s); its exit code and stderr.
std::pair<std::optional<int>, std::string> runToEnd(const std::vector<std::string>& argv) {
  TempDir dir;
  ChildProcess child(argv, dir.path(), "child");
  const auto code = child.wait(10s);
  return {code, child.errors() + child.output()};
}

TEST(ServiceCommandLine, HelpExitsZeroAndABadOptionExitsTwoWithOneLine) {
  for (const std::string binary : {DAISY_SIM, DAISY_CAMERA, DAISY_FEATURE}) {
    TempDir dir;
    ChildProcess help({binary, "--help"}, dir.path(), "help");
    EXPECT_EQ(help.wait(10s), 0) << binary;
    EXPECT_NE(help.output().find("--domain"), std::string::npos) << binary;
    ChildProcess bad({binary, "--no-such-option"}, dir.path(), "bad");
    EXPECT_EQ(bad.wait(10s), 2) << binary;
    EXPECT_EQ(lineCount(bad.errors()), 1u) << binary << ": " << bad.errors();
    EXPECT_EQ(bad.errors().rfind("daisy-", 0), 0u) << bad.errors();
  }
}

TEST(ServiceCommandLine, BadSourcesAndMissingScenarioExitTwoWithOneLine) {
  const std::string scenario = scenarioPath();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{DAISY_CAMERA, "--scenario", scenario, "--camera", "wmr1-fwd", "--source", "webcam"}, "unknown source 'webcam'"},
      {{DAISY_CAMERA, "--scenario", scenario, "--camera", "wmr1-fwd", "--source", "folder:/nonexistent/daisy"},
       "does not exist"},
      {{DAISY_CAMERA, "--scenario", scenario, "--camera", "wmr1-fwd", "--source", "video:/nonexistent.mp4"},
       "does not exist"},
      {{DAISY_CAMERA, "--scenario", scenario, "--camera", "wmr1-fwd", "--source", "video:" + scenario},
       "cannot open video"},
      {{DAISY_CAMERA, "--scenario", scenario, "--camera", "wmr1-fwd", "--source", "device:97"},
       "cannot open device /dev/video97"},
      {{DAISY_CAMERA, "--scenario", scenario, "--camera", "nope"}, "no camera 'nope'"},
      {{DAISY_CAMERA, "--instance", "camera", "--camera", "wmr1-fwd"}, "--scenario FILE is required"},
      {{DAISY_SIM}, "--scenario FILE is required"},
      {{DAISY_SIM, "--scenario", scenario, "--rate", "0"}, "--rate"},
      {{DAISY_FEATURE}, "--camera"},
      {{DAISY_FEATURE, "--instance", "feature", "--camera", "c", "--detector", "sift"}, "--detector"},
  };
  for (const auto& [argv, expected] : cases) {
    const auto [code, errors] = runToEnd(argv);
    EXPECT_EQ(code, 2) << argv[0] << " " << argv.back() << ": " << errors;
    EXPECT_EQ(lineCount(errors), 1u) << errors;
    EXPECT_NE(errors.find(expected), std::string::npos) << errors;
  }
}

/// Latest value of every counter of the heartbeats of `service_name` taken from `reader`.
void collectCounters(transport::Reader<msg::Heartbeat>& reader, const std::string& service_name,
                     std::map<std::string, std::uint64_t>& counters) {
  for (auto& beat : reader.take()) {
    if (beat.data.service_name != service_name) continue;
    for (const auto& c : beat.data.counters) counters[c.name] = c.value;
  }
}

TEST(Feature, DropsAndCountsMalformedImagesAndKeepsRunning) {
  TempDir dir;
  transport::Participant participant(transport::ParticipantOptions::loopback(transport::Backend::kFastDds, kDomain));
  auto heartbeats = participant.createReader<msg::Heartbeat>(transport::topics::kHeartbeat, {},
                                                             transport::defaultQos<msg::Heartbeat>(), 4096);
  auto features = participant.createReader<msg::FrameFeatures>(transport::topics::kFeatures);
  auto images = participant.createWriter<msg::Image>(transport::topics::image("bench-cam"),
                                                     transport::qosProfile(transport::QosProfile::kSensorData));
  auto infos = participant.createWriter<msg::CameraInfo>(transport::topics::kCameraInfo);
  ChildProcess feature(common({DAISY_FEATURE, "--instance", "feature", "--camera", "bench-cam"}), dir.path(), "feature");
  ASSERT_TRUE(images.waitForReaders(1, 30s)) << feature.errors();

  const std::uint64_t camera_id = runtime::stableId("bench-cam");
  auto image = [&](std::uint32_t width, std::uint32_t height, std::string encoding, std::size_t bytes) {
    msg::Image m;
    m.camera_id = camera_id;
    m.vehicle_id = 1;
    m.stamp_ns = runtime::nowNs();
    m.width_px = width;
    m.height_px = height;
    m.encoding = std::move(encoding);
    m.step_bytes = width * (m.encoding == "mono16" ? 2 : 1);
    m.pixels.assign(bytes, 128);
    return m;
  };
  auto send = [&](msg::Image m) {
    images.write(m);
    std::this_thread::sleep_for(150ms);  // one at a time: none is replaced in the mailbox
  };
  // Before any CameraInfo; until the feature's reader has matched too, a best-effort image may be lost.
  std::map<std::string, std::uint64_t> counters;
  const auto match_deadline = std::chrono::steady_clock::now() + 20s;
  while (counters["dropped.no_camera_info"] == 0 && std::chrono::steady_clock::now() < match_deadline) {
    send(image(64, 48, "mono8", 64 * 48));
    collectCounters(heartbeats, "feature", counters);
  }
  ASSERT_GT(counters["dropped.no_camera_info"], 0u) << feature.errors();
  std::this_thread::sleep_for(500ms);  // the last heartbeat before the CameraInfo counts every no-info image
  collectCounters(heartbeats, "feature", counters);
  const std::uint64_t no_info = counters["dropped.no_camera_info"];
  msg::CameraInfo info;
  info.camera_id = camera_id;
  info.vehicle_id = 1;
  info.camera_name = "bench-cam";
  info.stamp_ns = runtime::nowNs();
  info.width_px = 64;
  info.height_px = 48;
  info.fx_px = info.fy_px = 60;
  info.cx_px = 32;
  info.cy_px = 24;
  info.distortion = {0, 0, 0, 0, 0};
  ASSERT_TRUE(infos.write(info));
  std::this_thread::sleep_for(500ms);
  send(image(64, 48, "mono8", 64 * 48));        // good
  send(image(32, 24, "mono8", 32 * 24));        // size differs from the CameraInfo
  send(image(64, 48, "mono16", 2 * 64 * 48));   // an encoding the detector does not take
  send(image(64, 48, "mono8", 64 * 47));        // too few bytes: the transport drops it
  msg::Image unstamped = image(64, 48, "mono8", 64 * 48);
  unstamped.stamp_ns = 0;
  send(unstamped);
  send(image(64, 48, "mono8", 64 * 48));        // good again: still running

  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (std::chrono::steady_clock::now() < deadline && counters["processed.frames"] < 2) {
    heartbeats.waitForSample(100ms);
    collectCounters(heartbeats, "feature", counters);
  }
  EXPECT_EQ(counters["processed.frames"], 2u);
  EXPECT_EQ(counters["received.frames"], no_info + 4);  // the transport's drops never reach the service
  EXPECT_EQ(counters["dropped.no_camera_info"], no_info);
  EXPECT_EQ(counters["dropped.size_mismatch"], 1u);
  EXPECT_EQ(counters["dropped.bad_encoding"], 1u);
  EXPECT_EQ(counters["dropped.image.image_size_mismatch"], 1u);
  EXPECT_EQ(counters["dropped.image.zero_stamp"], 1u);
  EXPECT_EQ(counters["dropped.behind"], 0u);
  EXPECT_TRUE(feature.running());
  std::size_t published = 0;
  for (const auto& f : features.take()) {
    EXPECT_EQ(f.data.camera_id, camera_id);
    EXPECT_TRUE(f.data.targets.empty());
    ++published;
  }
  EXPECT_EQ(published, 2u);
  feature.terminate();
  EXPECT_EQ(feature.wait(1s), 0) << feature.errors();
}

struct Percentiles {
  double p50 = 0, p99 = 0, max = 0;
};
Percentiles percentiles(std::vector<double> v) {
  if (v.empty()) return {};
  std::sort(v.begin(), v.end());
  auto at = [&](double q) { return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)]; };
  return {at(0.5), at(0.99), v.back()};
}

/// DDS vendor of each process and the test's own participant; mixed runs camera and feature on Cyclone DDS.
struct Vendors {
  const char* name;
  std::uint32_t domain;
  const char* sim;
  const char* camera;
  const char* feature;
  transport::Backend test;
};

class SimCameraFeature : public ::testing::TestWithParam<Vendors> {};

TEST_P(SimCameraFeature, FeaturesCarryTheRenderedTargetsAndEveryProcessStopsOnSigterm) {
  const Vendors vendors = GetParam();
  if (!transport::backendAvailable(transport::Backend::kFastDds) ||
      !transport::backendAvailable(transport::Backend::kCycloneDds)) {
    GTEST_SKIP() << "needs both DDS vendors";
  }
  auto loaded = scenario::loadScenario(scenarioPath());
  ASSERT_TRUE(loaded.ok()) << loaded.message();
  const scenario::Scenario& s = *loaded.scenario;
  const scenario::Vehicle& vehicle = s.vehicles[0];
  const scenario::Camera& camera = vehicle.cameras[0];
  const std::uint64_t camera_id = runtime::stableId(camera.id);
  constexpr double kDuration_s = 4.0;

  transport::Participant participant(transport::ParticipantOptions::loopback(vendors.test, vendors.domain));
  auto features = participant.createReader<msg::FrameFeatures>(transport::topics::kFeatures, {},
                                                               transport::defaultQos<msg::FrameFeatures>(), 4096);
  auto heartbeats = participant.createReader<msg::Heartbeat>(transport::topics::kHeartbeat, {},
                                                             transport::defaultQos<msg::Heartbeat>(), 4096);

  TempDir dir;
  ChildProcess feature(common({DAISY_FEATURE, "--instance", "feature", "--camera", camera.id, "--scenario", scenarioPath()}, vendors.domain,
                              vendors.feature),
                       dir.path(), "feature");
  ChildProcess cam(common({DAISY_CAMERA, "--instance", "camera", "--camera", camera.id, "--scenario", scenarioPath()}, vendors.domain,
                          vendors.camera),
                   dir.path(), "camera");
  // Start the simulator once camera and feature run (their set-up takes seconds on a loaded machine), with
  // 4 s for the simulator's own start and discovery.
  std::set<std::string> running;
  const auto ready_deadline = std::chrono::steady_clock::now() + 30s;
  while (running.size() < 2 && std::chrono::steady_clock::now() < ready_deadline) {
    heartbeats.waitForSample(100ms);
    for (auto& beat : heartbeats.take()) {
      if (beat.data.state == msg::ServiceState::kRunning) running.insert(beat.data.service_name);
    }
  }
  ASSERT_EQ(running.size(), 2u) << "feature: " << feature.errors() << "\ncamera: " << cam.errors();
  const std::int64_t epoch_ns = runtime::nowNs() + 4'000'000'000;
  ChildProcess sim(common({DAISY_SIM, "--scenario", scenarioPath(), "--epoch-ns", std::to_string(epoch_ns), "--duration",
                           std::to_string(kDuration_s), "--on-end", "wait"},
                          vendors.domain, vendors.sim),
                   dir.path(), "sim");
  ASSERT_TRUE(feature.started() && cam.started() && sim.started());

  std::vector<std::pair<msg::FrameFeatures, std::int64_t>> received;  // with wall clock at reception
  const std::int64_t end_ns = epoch_ns + static_cast<std::int64_t>(kDuration_s * 1e9) + 1'500'000'000;
  while (runtime::nowNs() < end_ns) {
    features.waitForSample(100ms);
    const std::int64_t now = runtime::nowNs();
    for (auto& sample : features.take()) received.emplace_back(std::move(sample.data), now);
    ASSERT_TRUE(feature.running() && cam.running() && sim.running())
        << "feature: " << feature.errors() << "\ncamera: " << cam.errors() << "\nsim: " << sim.errors();
  }

  // Every frame of the forward camera (30 Hz over 4 s: 121) should come through; allow for a loaded machine.
  const std::size_t frames_due = static_cast<std::size_t>(kDuration_s * camera.rate_hz) + 1;
  EXPECT_GE(received.size(), frames_due * 8 / 10) << feature.errors() << cam.errors();

  std::size_t complete = 0, expected_total = 0;
  double worst_corner_px = 0;
  std::string worst_where;
  std::set<std::uint32_t> codes_seen;
  std::vector<double> latency_ms;
  std::uint64_t last_sequence = 0;
  for (const auto& [f, wall_ns] : received) {
    ASSERT_EQ(f.camera_id, camera_id);
    EXPECT_EQ(f.vehicle_id, runtime::stableId(vehicle.id));
    EXPECT_GT(f.sequence_number, last_sequence);
    last_sequence = f.sequence_number;
    latency_ms.push_back(static_cast<double>(wall_ns - f.stamp_ns) * 1e-6);
    const std::int64_t t_ns = f.stamp_ns - epoch_ns;
    ASSERT_GE(t_ns, 0);
    const double t_s = static_cast<double>(t_ns) * 1e-9;
    const auto T_G_C = scenario::cameraPoseAt(vehicle, camera, t_s);
    std::map<std::uint32_t, scenario::TargetInImage> in_view, clearly_in_view;
    for (std::size_t i = 0; i < s.targets.size(); ++i) {
      const auto& target = s.targets[i];
      if (target.family != scenario::TargetFamily::kAprilTag36h11) continue;
      const auto seen = scenario::projectTarget(camera.intrinsics, T_G_C, target, i);
      if (!seen.in_front || !seen.facing) continue;
      in_view[static_cast<std::uint32_t>(target.code)] = seen;
      // Clearly in view: big enough, and the white quiet zone (one cell, 1/8 of the side) inside the image too.
      const double margin_px = 10 + seen.min_side_px / 8;
      const bool clear_of_border = std::all_of(seen.corners_px.begin(), seen.corners_px.end(), [&](const auto& c) {
        return c.x() > margin_px && c.y() > margin_px && c.x() < camera.intrinsics.width_px - margin_px &&
               c.y() < camera.intrinsics.height_px - margin_px;
      });
      if (seen.inside_image && clear_of_border && seen.min_side_px >= 30) {
        clearly_in_view[static_cast<std::uint32_t>(target.code)] = seen;
      }
    }
    std::set<std::uint32_t> detected;
    for (const auto& obs : f.targets) {
      EXPECT_EQ(obs.family, "apriltag36h11");
      EXPECT_EQ(obs.target_id, runtime::targetKey("apriltag36h11", obs.code));
      EXPECT_TRUE(in_view.count(obs.code)) << "code " << obs.code << " is not in view at t = " << t_s;
      detected.insert(obs.code);
      codes_seen.insert(obs.code);
      const auto it = clearly_in_view.find(obs.code);
      if (it == clearly_in_view.end()) continue;
      for (int i = 0; i < 4; ++i) {
        // Features carry undistorted corners: K * normalize(exact projection).
        const Eigen::Vector2d n = camera.intrinsics.normalize(it->second.corners_px[i]);
        const Eigen::Vector2d truth(camera.intrinsics.fx * n.x() + camera.intrinsics.cx,
                                    camera.intrinsics.fy * n.y() + camera.intrinsics.cy);
        const Eigen::Vector2d seen(obs.corners_px[2 * i], obs.corners_px[2 * i + 1]);
        if ((seen - truth).norm() > worst_corner_px) {
          worst_corner_px = (seen - truth).norm();
          worst_where = "code " + std::to_string(obs.code) + " at t = " + std::to_string(t_s) + " s, shortest side " +
                        std::to_string(it->second.min_side_px) + " px";
        }
      }
    }
    expected_total += clearly_in_view.size();
    const bool all = std::all_of(clearly_in_view.begin(), clearly_in_view.end(),
                                 [&](const auto& kv) { return detected.count(kv.first) > 0; });
    if (all) ++complete;
  }
  EXPECT_GT(expected_total, 0u) << "no target in view: the test scene is wrong";
  EXPECT_TRUE(codes_seen.count(0)) << "the surveyed tag 0 was never reported";
  EXPECT_GE(static_cast<double>(complete), 0.95 * static_cast<double>(received.size()));
  EXPECT_LT(worst_corner_px, 0.5) << worst_where;
  const Percentiles latency = percentiles(latency_ms);
  std::printf("[%s] frames %zu of %zu due, all clearly visible tags found in %zu, codes seen %zu, worst corner %.3f px, "
              "stamp to features: p50 %.2f ms, p99 %.2f ms, max %.2f ms\n",
              vendors.name, received.size(), frames_due, complete, codes_seen.size(), worst_corner_px, latency.p50, latency.p99,
              latency.max);

  // The heartbeats carry the counters the fleet test relies on.
  std::map<std::string, std::uint64_t> feature_counters, camera_counters;
  for (auto& beat : heartbeats.take()) {
    auto& target = beat.data.service_name == "feature" ? feature_counters : camera_counters;
    if (beat.data.service_name != "feature" && beat.data.service_name != "camera") continue;
    for (const auto& c : beat.data.counters) target[c.name] = c.value;
  }
  EXPECT_TRUE(feature_counters.count("received.frames"));
  EXPECT_TRUE(feature_counters.count("processed.frames"));
  EXPECT_GT(feature_counters["processed.frames"], 0u);
  EXPECT_GT(feature_counters["time_us.detect_total"], 0u);
  EXPECT_GT(camera_counters["time_us.render_total"], 0u);
  if (feature_counters["processed.frames"] > 0 && camera_counters["published.frames"] > 0) {
    std::printf("mean render %.2f ms (%llu frames), mean detect %.2f ms (%llu frames), dropped.behind %llu\n",
                1e-3 * static_cast<double>(camera_counters["time_us.render_total"]) /
                    static_cast<double>(camera_counters["published.frames"]),
                static_cast<unsigned long long>(camera_counters["published.frames"]),
                1e-3 * static_cast<double>(feature_counters["time_us.detect_total"]) /
                    static_cast<double>(feature_counters["processed.frames"]),
                static_cast<unsigned long long>(feature_counters["processed.frames"]),
                static_cast<unsigned long long>(feature_counters["dropped.behind"]));
  }

  for (ChildProcess* child : {&sim, &cam, &feature}) {
    child->terminate();
    const auto start = std::chrono::steady_clock::now();
    const auto code = child->wait(1s);
    const double took_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(code, 0) << child->errors();
    EXPECT_LT(took_ms, 1000.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Dds, SimCameraFeature,
                         ::testing::Values(Vendors{"fastdds", 119, "fastdds", "fastdds", "fastdds", transport::Backend::kFastDds},
                                           Vendors{"cyclonedds", 118, "cyclonedds", "cyclonedds", "cyclonedds",
                                                   transport::Backend::kCycloneDds},
                                           Vendors{"mixed", 117, "fastdds", "cyclonedds", "cyclonedds",
                                                   transport::Backend::kFastDds}),
                         [](const auto& info) { return std::string(info.param.name); });

void PrintTo(const Vendors& v, std::ostream* os) { *os << v.name; }

}  // namespace
}  // namespace daisy
