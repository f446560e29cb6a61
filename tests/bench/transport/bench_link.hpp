#pragma once
// One side of the ping-pong benchmark over one path (daisy's API or a vendor's raw API). Every
// topic carries daisy::Image samples (mono8, width = payload bytes), reliable.
// A pong echoes every sample it receives on the same channel; a ping reports every reply's
// sequence number.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "transport/options.hpp"
#include "transport/qos.hpp"

namespace daisy::transport::bench {

struct LinkConfig {
  Backend backend = Backend::kFastDds;
  std::uint32_t domain = 50;
  bool pong = false;
  /// "daisy" or "raw": the paths of one process pair share the domain, each on its own topics.
  std::string path = "daisy";
};

/// Each link has two topic pairs. Latency: one sample in flight, keep last 1, as ddsperf's
/// ping-pong. Throughput: a pipelined burst, keep last 64 so that nothing in flight is replaced.
enum class Channel { kLatency, kThroughput };
inline constexpr Channel kChannels[] = {Channel::kLatency, Channel::kThroughput};

using OnReply = std::function<void(std::uint64_t sequence)>;

class Link {
 public:
  virtual ~Link() = default;
  /// Both directions of both channels matched (writer to a reader, reader from a writer).
  virtual bool matched() const = 0;
  /// Ping only: makes the sample to send `bytes` long.
  virtual void resize(std::size_t bytes) = 0;
  /// Ping only: writes the sample with `sequence` on `channel`. Latency: the last reply's buffer goes
  /// back out (no copy where the path allows it). Throughput: a copy of the prepared sample.
  virtual bool send(Channel channel, std::uint64_t sequence) = 0;
};

/// The ping's topic and the pong's topic of a path's channel.
std::string pingTopic(const LinkConfig& config, Channel channel);
std::string pongTopic(const LinkConfig& config, Channel channel);

std::unique_ptr<Link> makeDaisyLink(const LinkConfig& config, OnReply on_reply);
std::unique_ptr<Link> makeRawFastDdsLink(const LinkConfig& config, OnReply on_reply);
std::unique_ptr<Link> makeRawCycloneDdsLink(const LinkConfig& config, OnReply on_reply);

/// The QoS of a channel's topics: reliable, volatile, keep last 1 (latency; DAISY_BENCH_DEPTH
/// overrides) or 64 (throughput), writers block up to 5 s. Cyclone's reliable round trip grows
/// with the depth at these sizes (about 10% from 1 to 64 at 300 KB-2.7 MB here).
Qos benchQos(Channel channel);

}  // namespace daisy::transport::bench
