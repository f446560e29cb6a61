#pragma once
// One side of the ping-pong benchmark over one path (daisy's API or a vendor's raw API). Both
// directions carry daisy::Image samples (mono8, width = payload bytes), reliable.
// A pong echoes every sample it receives; a ping reports every reply's sequence number.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>

#include "transport/options.hpp"
#include "transport/qos.hpp"

namespace daisy::transport::bench {

struct LinkConfig {
  Backend backend = Backend::kFastDds;
  std::uint32_t domain = 50;
  bool pong = false;
};

using OnReply = std::function<void(std::uint64_t sequence)>;

class Link {
 public:
  virtual ~Link() = default;
  /// Both directions matched (writer to a reader, reader from a writer).
  virtual bool matched() const = 0;
  /// Ping only: makes the sample to send `bytes` long.
  virtual void resize(std::size_t bytes) = 0;
  /// Ping only: writes the sample with `sequence`. With reuse_reply the last reply's buffer goes
  /// back out (no copy where the path allows it); otherwise a copy of the prepared sample.
  virtual bool send(std::uint64_t sequence, bool reuse_reply) = 0;
};

inline constexpr const char* kPingTopic = "daisy/bench/ping";
inline constexpr const char* kPongTopic = "daisy/bench/pong";

std::unique_ptr<Link> makeDaisyLink(const LinkConfig& config, OnReply on_reply);
std::unique_ptr<Link> makeRawFastDdsLink(const LinkConfig& config, OnReply on_reply);
std::unique_ptr<Link> makeRawCycloneDdsLink(const LinkConfig& config, OnReply on_reply);

/// The QoS of both topics: reliable, volatile, keep last 64 (DAISY_BENCH_DEPTH overrides), writers
/// block up to 5 s. Cyclone: keep-all stalled 300 KB+ ping-pongs here; keep-last 1 gives a 720p
/// round trip near ddsperf's (3.6 ms) but keep-last 64 about 20-30 ms.
Qos benchQos();

}  // namespace daisy::transport::bench
