// The mothership's homography, fusion and servo services as real processes on loopback (DDS domains
// 210-212): exact corners of random drone poses published on daisy/features give, through
// daisy/uav/homography and daisy/uav/error, the errors of the UAV paper's definitions from the true geometry
// to 1e-6; a drone out of view is reported lost and held (zero command) until it is seen again, then
// steered. On Fast DDS, Cyclone DDS, and mixed (features, fusion and servo on Fast DDS, the homography
// service on Cyclone DDS).
#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "homography/uav_goal.hpp"
#include "runtime/service.hpp"
#include "transport/child_process.hpp"
#include "transport/participant.hpp"
#include "runtime/localization_messages.hpp"
#include "uav_test_support.hpp"

namespace daisy::services::fusion {
namespace {

using namespace std::chrono_literals;
using geometry::Pose;
using transport::Backend;
using transport::testing::ChildProcess;
using transport::testing::TempDir;

struct Config {
  const char* name;
  Backend test;        ///< the test's participant: features out, errors in
  Backend homography;
  Backend fusion;
  std::uint32_t domain;
};

class UavProcess : public ::testing::TestWithParam<Config> {};

std::vector<std::string> serviceArgs(const char* binary, Backend dds, std::uint32_t domain) {
  return {binary, "--scenario", testing::scenarioPath("mothership.json"), "--vehicle", "mothership", "--loopback",
          "--domain", std::to_string(domain), "--dds", std::string(transport::backendName(dds))};
}

TEST_P(UavProcess, ExactFeaturesGiveTheTrueErrorsThroughBothServices) {
  const Config config = GetParam();
  const testing::MothershipSite s;
  TempDir dir;
  const std::string goal_file = (dir.path() / "goal.json").string();
  ASSERT_EQ(homography::saveGoalFile(s.goal(), goal_file), "");
  auto homography_args = serviceArgs(DAISY_HOMOGRAPHY, config.homography, config.domain);
  homography_args.insert(homography_args.end(), {"--goal", goal_file});
  ChildProcess homography_service(homography_args, dir.path(), "homography");
  ChildProcess fusion_service(serviceArgs(DAISY_FUSION, config.fusion, config.domain), dir.path(), "fusion");
  auto servo_args = serviceArgs(DAISY_SERVO, config.fusion, config.domain);
  servo_args.erase(servo_args.begin() + 3, servo_args.begin() + 5);  // the servo serves every drone: no --vehicle
  ChildProcess servo_service(servo_args, dir.path(), "servo");

  transport::Participant participant(transport::ParticipantOptions::loopback(config.test, config.domain));
  auto features_writer = participant.createWriter<msg::FrameFeatures>(transport::topics::kFeatures);
  std::mutex mutex;
  std::map<std::pair<std::uint64_t, std::int64_t>, msg::UavError> errors;  // by drone and stamp
  std::size_t homographies = 0;
  std::map<std::pair<std::uint64_t, std::int64_t>, msg::CommandMode> commands;  // by drone and stamp
  auto error_reader = participant.createReader<msg::UavError>(transport::topics::kUavError,
      [&](transport::Sample<msg::UavError>&& e) {
        if (!e.info.valid_data) return;
        std::lock_guard<std::mutex> lock(mutex);
        errors[{e.data.uav_id, e.data.stamp_ns}] = e.data;
      });
  auto homography_reader = participant.createReader<msg::UavHomography>(transport::topics::kUavHomography,
      [&](transport::Sample<msg::UavHomography>&& h) {
        std::lock_guard<std::mutex> lock(mutex);
        if (h.info.valid_data && h.data.status == msg::UavStatus::kTracked && h.data.G.candidates.size() >= 1) ++homographies;
      });
  auto command_reader = participant.createReader<msg::VelocityCommand>(transport::topics::kUavCommand,
      [&](transport::Sample<msg::VelocityCommand>&& c) {
        std::lock_guard<std::mutex> lock(mutex);
        if (c.info.valid_data) commands[{c.data.uav_id, c.data.stamp_ns}] = c.data.mode;
      });
  ASSERT_TRUE(features_writer.waitForReaders(1, 30s)) << homography_service.errors();
  ASSERT_TRUE(command_reader.waitForWriters(1, 30s)) << servo_service.errors();
  ASSERT_TRUE(error_reader.waitForWriters(1, 30s)) << fusion_service.errors();
  ASSERT_TRUE(homography_reader.waitForWriters(1, 30s)) << homography_service.errors();
  // Matched on this side is not yet matched on the other (across vendors it can take a while): frames
  // go out until one comes back as errors, then the measured run starts.
  std::mt19937 rng(11);
  bool through = false;
  for (int k = 0; k < 200 && !through; ++k) {
    std::vector<Pose> ignored;
    features_writer.write(runtime::toMessage(s.randomFrame(0.0, runtime::nowNs() - 10'000'000'000, rng, ignored)));
    std::this_thread::sleep_for(100ms);
    std::lock_guard<std::mutex> lock(mutex);
    through = !errors.empty() && !commands.empty();
  }
  ASSERT_TRUE(through) << homography_service.errors() << fusion_service.errors();
  std::this_thread::sleep_for(300ms);
  {
    std::lock_guard<std::mutex> lock(mutex);
    errors.clear();
    commands.clear();
    homographies = 0;
  }

  constexpr int kFrames = 40;
  std::map<std::int64_t, std::vector<Pose>> truth;  // drones' poses by stamp
  const std::int64_t epoch = runtime::nowNs();
  // Then drone 2 (index 1) leaves the image for kOut images and comes back for kBack.
  constexpr int kOut = 10, kBack = 10, kImages = kFrames + kOut + kBack;
  std::set<std::int64_t> out_of_view, back_in_view;
  for (int k = 0; k < kImages; ++k) {
    const std::int64_t stamp = epoch + k * 33'333'333;
    std::vector<Pose> T_G_V;
    msg::FrameFeatures f = runtime::toMessage(s.randomFrame(40.0 * (k + 0.5) / kImages, stamp, rng, T_G_V));
    truth[stamp] = T_G_V;
    if (k >= kFrames && k < kFrames + kOut) {
      f.targets.erase(f.targets.begin() + 2);
      out_of_view.insert(stamp);
    } else if (k >= kFrames + kOut) {
      back_in_view.insert(stamp);
    }
    features_writer.write(f);
    std::this_thread::sleep_for(33ms);
  }
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (std::chrono::steady_clock::now() < deadline) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (errors.size() >= 3u * kImages && commands.size() >= 3u * kImages) break;
    }
    std::this_thread::sleep_for(50ms);
  }

  std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(errors.size(), 3u * kImages) << fusion_service.errors();
  EXPECT_EQ(homographies, 3u * kImages - kOut) << homography_service.errors();
  // The servo: drone 2 held at every image it was out of view, steered again once back.
  const std::uint64_t drone_2 = runtime::stableId(s.drone(1).id);
  int held = 0, steered_again = 0;
  for (const auto& [key, mode] : commands) {
    if (key.first != drone_2) continue;
    held += out_of_view.count(key.second) && mode == msg::CommandMode::kHold;
    steered_again += back_in_view.count(key.second) && mode == msg::CommandMode::kSteer;
  }
  std::printf("%s: drone 2 out of view for %d images: %d hold commands; back for %d images: %d steer commands\n",
              config.name, kOut, held, kBack, steered_again);
  EXPECT_EQ(held, kOut) << servo_service.errors();
  EXPECT_EQ(steered_again, kBack) << servo_service.errors();
  double worst_v = 0, worst_w = 0;
  int compared = 0;
  for (const auto& [key, e] : errors) {
    const auto& [uav_id, stamp] = key;
    std::size_t i = 0;
    while (i < 3 && runtime::stableId(s.drone(i).id) != uav_id) ++i;
    ASSERT_LT(i, 3u);
    if (i == 1 && out_of_view.count(stamp)) {
      EXPECT_EQ(e.status, msg::UavStatus::kLost) << e.detail;
      continue;
    }
    ASSERT_EQ(e.status, msg::UavStatus::kTracked) << e.detail;
    const auto expected = s.trueErrors(i, truth.at(stamp)[i]);
    worst_v = std::max(worst_v, (Eigen::Vector3d(e.e_v.data()) - expected.e_v).norm());
    worst_w = std::max(worst_w, (Eigen::Vector3d(e.e_omega.data()) - expected.e_w).norm());
    ++compared;
  }
  std::printf("%s: %d errors compared with the true geometry: worst |e_v - true| %.2e, |e_w - true| %.2e\n",
              config.name, compared, worst_v, worst_w);
  EXPECT_EQ(compared, 3 * kImages - kOut);
  EXPECT_LT(worst_v, 1e-6);
  EXPECT_LT(worst_w, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Backends, UavProcess,
                         ::testing::Values(Config{"fastdds", Backend::kFastDds, Backend::kFastDds, Backend::kFastDds, 210},
                                           Config{"cyclonedds", Backend::kCycloneDds, Backend::kCycloneDds,
                                                  Backend::kCycloneDds, 211},
                                           Config{"mixed", Backend::kFastDds, Backend::kCycloneDds, Backend::kFastDds, 212}),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace daisy::services::fusion
