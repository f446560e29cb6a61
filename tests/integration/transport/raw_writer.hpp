#pragma once
// Raw vendor writers for the receive-validation tests: they publish with the vendor's own API and
// generated types, bypassing daisy's writer, so a bad sample reaches daisy's reader as it would
// from any foreign process.

#include <cstdint>
#include <string>

namespace daisy::transport::testing {

/// A bad-sample case: which rule, which type.
/// kHugeSequence: a VehiclePose whose `sources` length field says 0xFFFFFFFF (Fast DDS writer only: it
/// patches the serialized bytes; no vendor reader hands such a sample to daisy).
enum class BadCase { kNanPose, kAsymmetricCovariance, kIndefiniteCovariance, kImageSize, kZeroStamp, kHugeSequence };

struct RawWriterArgs {
  std::uint32_t domain = 0;
  std::string topic;
  BadCase bad_case = BadCase::kNanPose;
  int timeout_s = 20;
};

/// True once SIGTERM arrived: the writer stops waiting and ends cleanly.
bool stopRequested();

/// Writes the bad sample (key 1) then a good one (key 2) on a reliable TRANSIENT_LOCAL topic,
/// waits for the reader to match and then to leave (or SIGTERM). 0 if both writes succeeded, a
/// reader matched or not.
int runRawFastDdsWriter(const RawWriterArgs& args);
int runRawCycloneDdsWriter(const RawWriterArgs& args);

}  // namespace daisy::transport::testing
