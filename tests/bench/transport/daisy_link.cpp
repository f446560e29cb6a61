#include <cstdlib>
#include <mutex>

#include "bench_link.hpp"
#include "transport/participant.hpp"

namespace daisy::transport::bench {

Qos benchQos() {
  Qos qos = qosProfile(QosProfile::kState);
  qos.depth = 64;  // >= the throughput window: nothing in flight is ever replaced
  if (const char* d = std::getenv("DAISY_BENCH_DEPTH")) qos.depth = std::atoi(d);
  qos.max_blocking_ms = 5000;
  return qos;
}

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
      : participant_(ParticipantOptions::loopback(config.backend, config.domain)),
        writer_(participant_.createWriter<msg::Image>(config.pong ? kPongTopic : kPingTopic, benchQos())),
        reader_(participant_.createReader<msg::Image>(
            config.pong ? kPingTopic : kPongTopic,
            [this, pong = config.pong, on_reply = std::move(on_reply)](Sample<msg::Image>&& s) {
              if (!s.info.valid_data) return;
              if (pong) {
                writer_.write(std::move(s.data));
                return;
              }
              const std::uint64_t seq = s.data.sequence_number;
              {
                std::lock_guard<std::mutex> lock(mutex_);
                reply_ = std::move(s.data);
              }
              on_reply(seq);
            },
            benchQos())) {}

  bool matched() const override { return writer_.matchedReaders() > 0 && reader_.matchedWriters() > 0; }
  void resize(std::size_t bytes) override {
    std::lock_guard<std::mutex> lock(mutex_);
    prepared_ = makeImage(bytes);
    reply_ = prepared_;
  }
  bool send(std::uint64_t sequence, bool reuse_reply) override {
    if (!reuse_reply) {
      prepared_.sequence_number = sequence;
      return writer_.write(prepared_);
    }
    msg::Image out;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      out = std::move(reply_);
    }
    out.sequence_number = sequence;
    return writer_.write(std::move(out));
  }

 private:
  Participant participant_;
  std::mutex mutex_;
  msg::Image prepared_;
  msg::Image reply_;
  Writer<msg::Image> writer_;
  Reader<msg::Image> reader_;  // last: its callbacks stop first
};

}  // namespace

std::unique_ptr<Link> makeDaisyLink(const LinkConfig& config, OnReply on_reply) {
  return std::make_unique<DaisyLink>(config, std::move(on_reply));
}

}  // namespace daisy::transport::bench
