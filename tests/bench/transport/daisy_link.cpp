#include <mutex>

#include "bench_link.hpp"
#include "transport/participant.hpp"

namespace daisy::transport::bench {
namespace {

msg::Image makeImage(std::size_t bytes) {
  msg::Image image;
  image.camera_id = 1;
  image.stamp_ns = 1;
  image.width_px = static_cast<std::uint32_t>(bytes);
  image.height_px = 1;
  image.step_bytes = static_cast<std::uint32_t>(bytes);
  image.encoding = "mono8";
  image.pixels.assign(bytes, 0x5a);
  return image;
}

class DaisyLink final : public Link {
 public:
  DaisyLink(const LinkConfig& config, OnReply on_reply)
      : pong_(config.pong),
        on_reply_(std::move(on_reply)),
        participant_(ParticipantOptions::loopback(config.backend, config.domain)),
        latency_(participant_, config, Channel::kLatency, *this),
        throughput_(participant_, config, Channel::kThroughput, *this) {}

  bool matched() const override { return latency_.matched() && throughput_.matched(); }
  void resize(std::size_t bytes) override {
    std::lock_guard<std::mutex> lock(mutex_);
    prepared_ = makeImage(bytes);
    reply_ = prepared_;
  }
  bool send(Channel channel, std::uint64_t sequence) override {
    if (channel == Channel::kThroughput) {
      prepared_.sequence_number = sequence;
      return throughput_.writer.write(prepared_);
    }
    msg::Image out;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      out = std::move(reply_);
    }
    out.sequence_number = sequence;
    return latency_.writer.write(std::move(out));
  }

 private:
  /// One channel: the pong echoes on it, the ping hands the latency reply's buffer back to send.
  struct Endpoints {
    Endpoints(Participant& participant, const LinkConfig& config, Channel channel, DaisyLink& link)
        : writer(participant.createWriter<msg::Image>(
              config.pong ? pongTopic(config, channel) : pingTopic(config, channel), benchQos(channel))),
          reader(participant.createReader<msg::Image>(
              config.pong ? pingTopic(config, channel) : pongTopic(config, channel),
              [this, &link, channel](Sample<msg::Image>&& s) { link.onSample(channel, *this, std::move(s)); },
              benchQos(channel))) {}
    bool matched() const { return writer.matchedReaders() > 0 && reader.matchedWriters() > 0; }
    Writer<msg::Image> writer;
    Reader<msg::Image> reader;  // last: its callbacks stop first
  };

  void onSample(Channel channel, Endpoints& endpoints, Sample<msg::Image>&& s) {
    if (!s.info.valid_data) return;
    if (pong_) {
      endpoints.writer.write(std::move(s.data));
      return;
    }
    const std::uint64_t seq = s.data.sequence_number;
    if (channel == Channel::kLatency) {
      std::lock_guard<std::mutex> lock(mutex_);
      reply_ = std::move(s.data);
    }
    on_reply_(seq);
  }

  bool pong_;
  OnReply on_reply_;
  Participant participant_;
  std::mutex mutex_;
  msg::Image prepared_;
  msg::Image reply_;
  Endpoints latency_;
  Endpoints throughput_;
};

}  // namespace

std::unique_ptr<Link> makeDaisyLink(const LinkConfig& config, OnReply on_reply) {
  return std::make_unique<DaisyLink>(config, std::move(on_reply));
}

}  // namespace daisy::transport::bench
