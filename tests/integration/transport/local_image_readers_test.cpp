// Images written and read in one process: a writer and three readers of its topic, two on the
// writer's participant and one on another. No reader may get a damaged frame (one whose pixels
// another reader took would fail validation and count as dropped), and with reliable QoS every
// reader gets every frame; best effort may lose some when the machine is busy (Fast DDS between
// participants). With Cyclone DDS this is local delivery, where a written sample reaches the
// readers without the network and daisy's reader takes the pixels of what it receives instead of
// copying them.

#include <gtest/gtest.h>

#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include "image_frames.hpp"
#include "transport/participant.hpp"

namespace daisy::transport {
namespace {

using namespace std::chrono_literals;
using testing::fillFrame;
using testing::FrameTally;
using testing::kImageTopic;

constexpr std::uint32_t kWidth = 640, kHeight = 480;
constexpr std::uint64_t kFrames = 30;

struct LocalCase {
  Backend backend;
  std::uint32_t domain;
  QosProfile profile;  ///< best effort (sensor data) or reliable (state)
  bool reliable() const { return profile == QosProfile::kState; }
};

class LocalImageReaders : public ::testing::TestWithParam<LocalCase> {};

TEST_P(LocalImageReaders, NoReaderGetsADamagedFrame) {
  const LocalCase c = GetParam();
  Participant writer_side(ParticipantOptions::loopback(c.backend, c.domain));
  Participant other(ParticipantOptions::loopback(c.backend, c.domain));
  Qos qos = qosProfile(c.profile);
  qos.depth = static_cast<int>(kFrames);  // deep enough that nothing is replaced

  std::mutex mutex;
  std::vector<FrameTally> tallies(3);
  std::vector<Reader<msg::Image>> readers;
  for (std::size_t i = 0; i < tallies.size(); ++i) {
    Participant& p = i == 2 ? other : writer_side;
    readers.push_back(p.createReader<msg::Image>(
        kImageTopic,
        [&, i](Sample<msg::Image>&& s) {
          if (!s.info.valid_data) return;
          std::lock_guard<std::mutex> lock(mutex);
          tallies[i].record(s.data, kWidth, kHeight);
        },
        qos));
  }
  auto writer = writer_side.createWriter<msg::Image>(kImageTopic, qos);
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (writer.matchedReaders() < 3 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(10ms);
  ASSERT_EQ(writer.matchedReaders(), 3);

  for (std::uint64_t seq = 1; seq <= kFrames; ++seq) {
    msg::Image image;
    fillFrame(image, seq, kWidth, kHeight);
    ASSERT_TRUE(writer.write(std::move(image)));
    std::this_thread::sleep_for(10ms);
  }
  const auto quiet = std::chrono::steady_clock::now() + (c.reliable() ? 10s : 2s);
  auto all_arrived = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    for (const FrameTally& t : tallies) {
      if (t.intact.size() + static_cast<std::size_t>(t.corrupt) < kFrames) return false;
    }
    return true;
  };
  while (!all_arrived() && std::chrono::steady_clock::now() < quiet) std::this_thread::sleep_for(10ms);

  std::lock_guard<std::mutex> lock(mutex);
  for (std::size_t i = 0; i < tallies.size(); ++i) {
    if (c.reliable()) {
      EXPECT_EQ(tallies[i].intact.size(), kFrames) << "reader " << i;
    } else {
      EXPECT_GT(tallies[i].intact.size(), 0u) << "reader " << i;
    }
    EXPECT_EQ(tallies[i].corrupt, 0u) << "reader " << i;
    EXPECT_EQ(readers[i].stats().dropped, 0u) << "reader " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, LocalImageReaders,
                         ::testing::Values(LocalCase{Backend::kFastDds, 82, QosProfile::kSensorData},
                                           LocalCase{Backend::kFastDds, 82, QosProfile::kState},
                                           LocalCase{Backend::kCycloneDds, 83, QosProfile::kSensorData},
                                           LocalCase{Backend::kCycloneDds, 83, QosProfile::kState}),
                         [](const ::testing::TestParamInfo<LocalCase>& info) {
                           return std::string(info.param.backend == Backend::kFastDds ? "Fast" : "Cyclone") +
                                  (info.param.profile == QosProfile::kSensorData ? "BestEffort" : "Reliable");
                         });

}  // namespace
}  // namespace daisy::transport
