// transport_raw_writer --dds fastdds|cyclonedds --domain N --topic T --case CASE [--timeout-s S]
// CASE: nan_pose, asymmetric_covariance, indefinite_covariance, image_size, zero_stamp, huge_sequence.

#include <signal.h>
#include <unistd.h>

#include <atomic>

#include <cstdio>
#include <string>

#include "raw_writer.hpp"

namespace {
std::atomic<bool> g_stop{false};
void onTerm(int) { g_stop = true; }
}  // namespace

bool daisy::transport::testing::stopRequested() { return g_stop.load(); }

using daisy::transport::testing::BadCase;
using daisy::transport::testing::RawWriterArgs;

int main(int argc, char** argv) {
  RawWriterArgs args;
  std::string dds, bad_case;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--dds") dds = v;
    else if (a == "--domain") args.domain = static_cast<std::uint32_t>(std::stoul(v));
    else if (a == "--topic") args.topic = v;
    else if (a == "--case") bad_case = v;
    else if (a == "--timeout-s") args.timeout_s = std::stoi(v);
  }
  if (bad_case == "nan_pose") args.bad_case = BadCase::kNanPose;
  else if (bad_case == "asymmetric_covariance") args.bad_case = BadCase::kAsymmetricCovariance;
  else if (bad_case == "indefinite_covariance") args.bad_case = BadCase::kIndefiniteCovariance;
  else if (bad_case == "image_size") args.bad_case = BadCase::kImageSize;
  else if (bad_case == "zero_stamp") args.bad_case = BadCase::kZeroStamp;
  else if (bad_case == "huge_sequence") args.bad_case = BadCase::kHugeSequence;
  else {
    std::fprintf(stderr, "transport_raw_writer: unknown --case '%s'\n", bad_case.c_str());
    return 64;
  }
  alarm(static_cast<unsigned>(args.timeout_s + 10));
  signal(SIGTERM, onTerm);
  if (dds == "fastdds") return daisy::transport::testing::runRawFastDdsWriter(args);
  if (dds == "cyclonedds") return daisy::transport::testing::runRawCycloneDdsWriter(args);
  std::fprintf(stderr, "transport_raw_writer: unknown --dds '%s'\n", dds.c_str());
  return 64;
}
