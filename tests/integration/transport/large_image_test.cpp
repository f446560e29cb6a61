// Large images at 30 Hz on loopback, best effort (the sensor-data profile), in separate processes:
// VGA RGB (921,600 B) and 720p RGB (2,764,800 B), every backend pair; no frame may be lost or
// damaged. The sizes that make this work (Fast DDS shared-memory segment, Cyclone message and
// fragment size, socket buffers) come from daisy's own LargeSampleOptions; the allocator setting
// (heap_tuning.hpp) and Cyclone's queued delivery of best-effort samples keep writer and reader
// from falling behind and bursting. Two more streams go from daisy's Cyclone writer (daisy's own
// Image type) to a reader of the idlc type through Cyclone's C API, one of a size that needs
// padding: the wire form must be Cyclone's own. Two more go to three readers in one process (two
// on one participant): every reader must get every frame intact, although daisy's Cyclone reader
// takes the received pixels instead of copying them.

#include <gtest/gtest.h>

#include <string>

#include "child_process.hpp"
#include "transport/options.hpp"

namespace daisy::transport {
namespace {

using namespace std::chrono_literals;
using testing::ChildProcess;
using testing::TempDir;

struct StreamCase {
  Backend writer;
  Backend reader;
  std::uint32_t width;
  std::uint32_t height;
  std::uint32_t domain;
  bool generated_reader = false;  ///< the reader: transport_raw_image_reader (Cyclone, idlc type)
  int readers = 1;                ///< daisy readers in the reader process
};

class LargeImages : public ::testing::TestWithParam<StreamCase> {};

TEST_P(LargeImages, EveryFrameAt30HzArrivesIntact) {
  const StreamCase c = GetParam();
  TempDir dir;
  auto args = [&](const char* role, Backend b) {
    return std::vector<std::string>{DAISY_TRANSPORT_PEER, "--role", role, "--dds", std::string(backendName(b)),
                                    "--domain", std::to_string(c.domain), "--scenario", "images",
                                    "--width", std::to_string(c.width), "--height", std::to_string(c.height),
                                    "--frames", "60", "--rate-hz", "30", "--timeout-s", "30",
                                    "--readers", std::to_string(c.readers)};
  };
  const std::vector<std::string> raw_reader = {DAISY_RAW_IMAGE_READER, "--domain", std::to_string(c.domain),
                                               "--width", std::to_string(c.width), "--height", std::to_string(c.height),
                                               "--frames", "60", "--timeout-s", "30"};
  ChildProcess reader(c.generated_reader ? raw_reader : args("reader", c.reader), dir.path(), "reader");
  ChildProcess writer(args("writer", c.writer), dir.path(), "writer");
  const auto reader_exit = reader.wait(45s);
  const auto writer_exit = writer.wait(15s);
  EXPECT_EQ(reader_exit, 0) << reader.output() << reader.errors();
  EXPECT_EQ(writer_exit, 0) << writer.output() << writer.errors();
  EXPECT_NE(reader.output().find("RESULT images received 60 of 60, corrupt 0"), std::string::npos) << reader.output();
}

const auto kFast = Backend::kFastDds;
const auto kCyclone = Backend::kCycloneDds;
INSTANTIATE_TEST_SUITE_P(
    Streams, LargeImages,
    ::testing::Values(StreamCase{kFast, kFast, 640, 480, 30}, StreamCase{kCyclone, kCyclone, 640, 480, 31},
                      StreamCase{kFast, kCyclone, 640, 480, 32}, StreamCase{kCyclone, kFast, 640, 480, 33},
                      StreamCase{kFast, kFast, 1280, 720, 34}, StreamCase{kCyclone, kCyclone, 1280, 720, 35},
                      StreamCase{kFast, kCyclone, 1280, 720, 36}, StreamCase{kCyclone, kFast, 1280, 720, 37},
                      StreamCase{kCyclone, kCyclone, 640, 480, 38, true},
                      StreamCase{kCyclone, kCyclone, 641, 479, 39, true},  // 921,117 B: padded to 4
                      StreamCase{kCyclone, kCyclone, 640, 480, 40, false, 3},
                      StreamCase{kFast, kFast, 640, 480, 41, false, 3}),
    [](const ::testing::TestParamInfo<StreamCase>& info) {
      const auto n = [](Backend b) { return b == Backend::kFastDds ? std::string("Fast") : std::string("Cyclone"); };
      return n(info.param.writer) + "To" + (info.param.generated_reader ? std::string("CycloneIdlc") : n(info.param.reader)) +
             "_" + std::to_string(info.param.width) + "x" + std::to_string(info.param.height) +
             (info.param.readers > 1 ? "_" + std::to_string(info.param.readers) + "Readers" : std::string());
    });

}  // namespace
}  // namespace daisy::transport
