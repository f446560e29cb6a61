// Fast DDS <-> Cyclone DDS interoperability, in separate processes through daisy's API: every
// message type, several keyed instances, dispose and unregister, and TRANSIENT_LOCAL late joiners,
// in both directions (and each vendor with itself). Each case uses its own DDS domain id.

#include <gtest/gtest.h>

#include <string>

#include "child_process.hpp"
#include "transport/options.hpp"

namespace daisy::transport {
namespace {

using testing::ChildProcess;
using testing::TempDir;
using namespace std::chrono_literals;

const char* const kTypes[] = {"Image",      "CameraInfo",     "FrameFeatures", "HomographyEstimate", "VehiclePose", "Odometry",
                              "TargetEstimate", "UavHomography", "UavError", "VelocityCommand", "SimTruth", "Heartbeat"};

struct Direction {
  Backend writer;
  Backend reader;
  std::uint32_t domain_base;
};

std::string name(Backend b) { return std::string(backendName(b)); }

std::vector<std::string> peerArgs(const std::string& role, Backend b, std::uint32_t domain, const std::string& scenario) {
  return {DAISY_TRANSPORT_PEER, "--role", role, "--dds", name(b), "--domain", std::to_string(domain),
          "--scenario", scenario, "--instances", "3", "--timeout-s", "30"};
}

void expectEveryTypeOk(const std::string& output) {
  std::string missing;
  for (const char* type : kTypes) {
    if (output.find(std::string("RESULT ") + type + " ok") == std::string::npos) missing += std::string(" ") + type;
  }
  EXPECT_TRUE(missing.empty()) << "not ok:" << missing << "\n" << output;
}

class Interop : public ::testing::TestWithParam<Direction> {};

TEST_P(Interop, EveryTypeArrivesFieldByFieldWithDisposeAndUnregister) {
  const Direction d = GetParam();
  TempDir dir;
  ChildProcess reader(peerArgs("reader", d.reader, d.domain_base, "live"), dir.path(), "reader");
  ChildProcess writer(peerArgs("writer", d.writer, d.domain_base, "live"), dir.path(), "writer");
  ASSERT_TRUE(reader.started() && writer.started());
  const auto reader_exit = reader.wait(45s);
  const auto writer_exit = writer.wait(15s);
  EXPECT_EQ(reader_exit, 0) << reader.output() << reader.errors();
  EXPECT_EQ(writer_exit, 0) << writer.output() << writer.errors();
  expectEveryTypeOk(reader.output());
}

TEST_P(Interop, LateJoinerGetsTheLastSampleOfEveryInstance) {
  const Direction d = GetParam();
  TempDir dir;
  ChildProcess writer(peerArgs("writer", d.writer, d.domain_base + 1, "late"), dir.path(), "writer");
  ASSERT_TRUE(writer.waitForOutput("READY", 20s)) << writer.output() << writer.errors();
  std::this_thread::sleep_for(300ms);  // the reader joins after the data were written
  ChildProcess reader(peerArgs("reader", d.reader, d.domain_base + 1, "late"), dir.path(), "reader");
  const auto reader_exit = reader.wait(45s);
  const auto writer_exit = writer.wait(15s);
  EXPECT_EQ(reader_exit, 0) << reader.output() << reader.errors();
  EXPECT_EQ(writer_exit, 0) << writer.output() << writer.errors();
  expectEveryTypeOk(reader.output());
}

INSTANTIATE_TEST_SUITE_P(
    Directions, Interop,
    ::testing::Values(Direction{Backend::kFastDds, Backend::kCycloneDds, 10},
                      Direction{Backend::kCycloneDds, Backend::kFastDds, 12},
                      Direction{Backend::kFastDds, Backend::kFastDds, 14},
                      Direction{Backend::kCycloneDds, Backend::kCycloneDds, 16}),
    [](const ::testing::TestParamInfo<Direction>& info) {
      const auto short_name = [](Backend b) { return b == Backend::kFastDds ? std::string("Fast") : std::string("Cyclone"); };
      return short_name(info.param.writer) + "To" + short_name(info.param.reader);
    });

}  // namespace
}  // namespace daisy::transport
