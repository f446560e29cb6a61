// The mothership's homography and fusion services as real processes on loopback (DDS domains 210-212):
// exact corners of random drone poses published on daisy/features give, through daisy/uav/homography and
// daisy/uav/error, the errors of the UAV paper's definitions from the true geometry to 1e-6; a drone out of
// view is reported lost. On Fast DDS, Cyclone DDS, and mixed (features and fusion on Fast DDS, the
// homography service on Cyclone DDS).
#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <mutex>
#include <thread>

#include "homography/uav_goal.hpp"
#include "runtime/service.hpp"
#include "transport/child_process.hpp"
#include "transport/participant.hpp"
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

  transport::Participant participant(transport::ParticipantOptions::loopback(config.test, config.domain));
  auto features_writer = participant.createWriter<msg::FrameFeatures>(transport::topics::kFeatures);
  std::mutex mutex;
  std::map<std::pair<std::uint64_t, std::int64_t>, msg::UavError> errors;  // by drone and stamp
  std::size_t homographies = 0;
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
  ASSERT_TRUE(features_writer.waitForReaders(1, 30s)) << homography_service.errors();
  ASSERT_TRUE(error_reader.waitForWriters(1, 30s)) << fusion_service.errors();
  ASSERT_TRUE(homography_reader.waitForWriters(1, 30s)) << homography_service.errors();
  // Matched on this side is not yet matched on the other (across vendors it can take a while): frames
  // go out until one comes back as errors, then the measured run starts.
  std::mt19937 rng(11);
  bool through = false;
  for (int k = 0; k < 200 && !through; ++k) {
    std::vector<Pose> ignored;
    features_writer.write(s.randomFrame(0.0, runtime::nowNs() - 10'000'000'000, rng, ignored));
    std::this_thread::sleep_for(100ms);
    std::lock_guard<std::mutex> lock(mutex);
    through = !errors.empty();
  }
  ASSERT_TRUE(through) << homography_service.errors() << fusion_service.errors();
  std::this_thread::sleep_for(300ms);
  {
    std::lock_guard<std::mutex> lock(mutex);
    errors.clear();
    homographies = 0;
  }

  constexpr int kFrames = 40;
  std::map<std::int64_t, std::vector<Pose>> truth;  // drones' poses by stamp
  const std::int64_t epoch = runtime::nowNs();
  for (int k = 0; k < kFrames; ++k) {
    const std::int64_t stamp = epoch + k * 33'333'333;
    std::vector<Pose> T_G_V;
    const msg::FrameFeatures f = s.randomFrame(40.0 * (k + 0.5) / kFrames, stamp, rng, T_G_V);
    truth[stamp] = T_G_V;
    features_writer.write(f);
    std::this_thread::sleep_for(33ms);
  }
  // One more image without drone 2's target: it is lost, the others tracked.
  std::vector<Pose> T_G_V;
  msg::FrameFeatures last = s.randomFrame(20.0, epoch + kFrames * 33'333'333, rng, T_G_V);
  last.targets.erase(last.targets.begin() + 2);
  features_writer.write(last);
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (std::chrono::steady_clock::now() < deadline) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (errors.size() >= 3 * (kFrames + 1)) break;
    }
    std::this_thread::sleep_for(50ms);
  }

  std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(errors.size(), 3u * (kFrames + 1)) << fusion_service.errors();
  EXPECT_EQ(homographies, 3u * kFrames + 2) << homography_service.errors();
  double worst_v = 0, worst_w = 0;
  int compared = 0;
  for (const auto& [key, e] : errors) {
    const auto& [uav_id, stamp] = key;
    std::size_t i = 0;
    while (i < 3 && runtime::stableId(s.drone(i).id) != uav_id) ++i;
    ASSERT_LT(i, 3u);
    if (stamp == last.stamp_ns) {
      EXPECT_EQ(e.status, i == 1 ? msg::UavStatus::kLost : msg::UavStatus::kTracked) << "drone " << i << ": " << e.detail;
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
  EXPECT_EQ(compared, 3 * kFrames);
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
