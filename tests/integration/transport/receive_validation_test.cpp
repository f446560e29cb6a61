// Receive-side validation: a raw vendor writer in another process sends one bad sample and one
// good one; daisy's reader must hand over only the good one and count the bad one under the
// rule it breaks. Every rule, from both vendors, into both backends.

#include <gtest/gtest.h>

#include "child_process.hpp"
#include "test_samples.hpp"
#include "transport/participant.hpp"

namespace daisy::transport {
namespace {

using namespace std::chrono_literals;
using testing::ChildProcess;
using testing::TempDir;

struct Case {
  const char* name;        // --case of transport_raw_writer
  DropReason reason;
};
const Case kCases[] = {
    {"nan_pose", DropReason::kNonFinite},
    {"asymmetric_covariance", DropReason::kCovarianceNotSymmetric},
    {"indefinite_covariance", DropReason::kCovarianceNotPsd},
    {"image_size", DropReason::kImageSizeMismatch},
    {"zero_stamp", DropReason::kZeroStamp},
};

struct Pair {
  Backend raw;
  Backend daisy;
  std::uint32_t domain_base;
};

Qos testQos() {
  Qos qos = qosProfile(QosProfile::kMap);
  qos.depth = 8;
  return qos;
}

template <class T>
void runCase(const Pair& pair, std::size_t index) {
  const Case& c = kCases[index];
  const std::uint32_t domain = pair.domain_base + static_cast<std::uint32_t>(index);
  const std::string topic = std::string("daisy/test/validation/") + c.name;
  Participant participant(ParticipantOptions::loopback(pair.daisy, domain));
  auto reader = participant.createReader<T>(topic, {}, testQos());
  TempDir dir;
  ChildProcess writer({DAISY_TRANSPORT_RAW_WRITER, "--dds", std::string(backendName(pair.raw)), "--domain",
                       std::to_string(domain), "--topic", topic, "--case", c.name, "--timeout-s", "20"},
                      dir.path(), "raw_writer");
  ASSERT_TRUE(writer.started());
  // Both samples come in order on one reliable writer: once the good one is here, so was the bad.
  std::vector<Sample<T>> samples;
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (samples.empty() && std::chrono::steady_clock::now() < deadline) {
    reader.waitForSample(100ms);
    samples = reader.take();
  }
  const ReaderStats stats = reader.stats();
  ASSERT_EQ(samples.size(), 1u) << c.name << ": " << writer.errors();
  EXPECT_EQ(samples[0].data, testing::makeSample<T>(2, 1)) << c.name;
  EXPECT_EQ(stats.received, 2u) << c.name;
  EXPECT_EQ(stats.delivered, 1u) << c.name;
  EXPECT_EQ(stats.dropped, 1u) << c.name;
  EXPECT_EQ(stats.droppedFor(c.reason), 1u) << c.name << " counted under another reason";
  writer.terminate();
  EXPECT_EQ(writer.wait(15s), 0) << c.name << " raw writer: " << writer.errors();
}

class ReceiveValidation : public ::testing::TestWithParam<Pair> {};

TEST_P(ReceiveValidation, DropsAndCountsNaNInPose) { runCase<msg::VehiclePose>(GetParam(), 0); }
TEST_P(ReceiveValidation, DropsAndCountsAsymmetricCovariance) { runCase<msg::TargetEstimate>(GetParam(), 1); }
TEST_P(ReceiveValidation, DropsAndCountsIndefiniteCovariance) { runCase<msg::VehiclePose>(GetParam(), 2); }
TEST_P(ReceiveValidation, DropsAndCountsImageByteCountMismatch) { runCase<msg::Image>(GetParam(), 3); }
TEST_P(ReceiveValidation, DropsAndCountsZeroStamp) { runCase<msg::VehiclePose>(GetParam(), 4); }

// A sample whose sequence length announces 4 G elements in a few hundred bytes: the vendor's reader
// must drop it (Fast DDS's generated type threw std::bad_alloc out of take, and the listener took the
// same change again, forever) and the good sample after it must arrive.
TEST_P(ReceiveValidation, ASequenceLengthBeyondItsBytesLosesOnlyThatSample) {
  const Pair pair = GetParam();
  if (pair.raw != Backend::kFastDds) GTEST_SKIP() << "the malformed sample comes from the Fast DDS raw writer";
  const std::uint32_t domain = pair.daisy == Backend::kCycloneDds ? 124 : 125;
  const std::string topic = "daisy/test/validation/huge_sequence";
  Participant participant(ParticipantOptions::loopback(pair.daisy, domain));
  auto reader = participant.createReader<msg::VehiclePose>(topic, {}, testQos());
  TempDir dir;
  ChildProcess writer({DAISY_TRANSPORT_RAW_WRITER, "--dds", "fastdds", "--domain", std::to_string(domain), "--topic",
                       topic, "--case", "huge_sequence", "--timeout-s", "20"},
                      dir.path(), "raw_writer");
  ASSERT_TRUE(writer.started());
  std::vector<Sample<msg::VehiclePose>> samples;
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (samples.empty() && std::chrono::steady_clock::now() < deadline) {
    reader.waitForSample(100ms);
    samples = reader.take();
  }
  ASSERT_EQ(samples.size(), 1u) << writer.errors();
  EXPECT_EQ(samples[0].data, testing::makeSample<msg::VehiclePose>(2, 1));
  writer.terminate();
  EXPECT_EQ(writer.wait(15s), 0) << writer.errors();
}

INSTANTIATE_TEST_SUITE_P(Vendors, ReceiveValidation,
                         ::testing::Values(Pair{Backend::kFastDds, Backend::kCycloneDds, 100},
                                           Pair{Backend::kCycloneDds, Backend::kFastDds, 105},
                                           Pair{Backend::kFastDds, Backend::kFastDds, 110},
                                           Pair{Backend::kCycloneDds, Backend::kCycloneDds, 115}),
                         [](const ::testing::TestParamInfo<Pair>& info) {
                           const auto n = [](Backend b) { return b == Backend::kFastDds ? "Fast" : "Cyclone"; };
                           return std::string("Raw") + n(info.param.raw) + "To" + n(info.param.daisy);
                         });

}  // namespace
}  // namespace daisy::transport
