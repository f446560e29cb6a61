// The raw Cyclone DDS path: C API over the idlc type, loaned samples echoed without a copy,
// configured exactly as daisy configures Cyclone (transport/cyclonedds/cyclonedds_qos.hpp).

#include <dds/dds.h>

#include <mutex>
#include <stdexcept>
#include <vector>

#include "bench_link.hpp"
#include "daisy.h"
#include "transport/cyclonedds/cyclonedds_qos.hpp"

namespace daisy::transport::bench {
namespace {

class RawCycloneLink final : public Link {
 public:
  RawCycloneLink(const LinkConfig& config, OnReply on_reply) : pong_(config.pong), on_reply_(std::move(on_reply)) {
    const std::string xml = cyclonedds::configXml(ParticipantOptions::loopback(config.backend, config.domain));
    // The other path of the process pair may have made the domain (the same configuration): then
    // this path joins it, as its second participant, and leaves its deletion to the creator.
    domain_ = dds_create_domain(config.domain, xml.c_str());
    if (domain_ == DDS_RETCODE_PRECONDITION_NOT_MET) domain_ = 0;
    participant_ = dds_create_participant(config.domain, nullptr, nullptr);
    for (const Channel channel : kChannels) {
      Endpoints& e = endpoints(channel);
      e.link = this;
      const dds_entity_t ping =
          dds_create_topic(participant_, &daisy_Image_desc, pingTopic(config, channel).c_str(), nullptr, nullptr);
      const dds_entity_t pong =
          dds_create_topic(participant_, &daisy_Image_desc, pongTopic(config, channel).c_str(), nullptr, nullptr);
      dds_qos_t* wq = dds_create_qos();
      cyclonedds::applyQos(benchQos(channel), wq, true);
      dds_qos_t* rq = dds_create_qos();
      cyclonedds::applyQos(benchQos(channel), rq, false);
      e.writer = dds_create_writer(participant_, pong_ ? pong : ping, wq, nullptr);
      dds_listener_t* listener = dds_create_listener(&e);
      dds_lset_data_available(listener, &RawCycloneLink::onData);
      e.reader = dds_create_reader(participant_, pong_ ? ping : pong, rq, listener);
      dds_delete_listener(listener);
      dds_delete_qos(wq);
      dds_delete_qos(rq);
      if (e.writer < 0 || e.reader < 0) throw std::runtime_error("raw cyclonedds: endpoints failed");
    }
    if (domain_ < 0 || participant_ < 0) throw std::runtime_error("raw cyclonedds: setup failed");
  }
  ~RawCycloneLink() override { dds_delete(domain_ != 0 ? domain_ : participant_); }

  bool matched() const override {
    for (const Endpoints* e : {&latency_, &throughput_}) {
      dds_publication_matched_status_t p{};
      dds_subscription_matched_status_t s{};
      dds_get_publication_matched_status(e->writer, &p);
      dds_get_subscription_matched_status(e->reader, &s);
      if (p.current_count == 0 || s.current_count == 0) return false;
    }
    return true;
  }
  void resize(std::size_t bytes) override {
    std::lock_guard<std::mutex> lock(mutex_);
    prepared_.assign(bytes, 0x5a);
  }
  /// The loaned reply went back to the reader: with the C API the prepared buffer (the same bytes)
  /// goes out without a copy on either channel.
  bool send(Channel channel, std::uint64_t sequence) override {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::uint8_t>& pixels = prepared_;
    daisy_Image image{};
    image.camera_id = 1;
    image.stamp_ns = 1;
    image.sequence_number = sequence;
    image.width_px = static_cast<std::uint32_t>(pixels.size());
    image.height_px = 1;
    image.step_bytes = static_cast<std::uint32_t>(pixels.size());
    image.encoding = const_cast<char*>("mono8");
    image.pixels._buffer = pixels.data();
    image.pixels._length = image.pixels._maximum = static_cast<std::uint32_t>(pixels.size());
    image.pixels._release = false;
    return dds_write(endpoints(channel).writer, &image) == DDS_RETCODE_OK;
  }

 private:
  struct Endpoints {
    RawCycloneLink* link = nullptr;
    dds_entity_t writer = 0;
    dds_entity_t reader = 0;
  };

  Endpoints& endpoints(Channel channel) { return channel == Channel::kLatency ? latency_ : throughput_; }

  static void onData(dds_entity_t reader, void* arg) {
    auto* e = static_cast<Endpoints*>(arg);
    e->link->drain(*e, reader);
  }
  void drain(const Endpoints& e, dds_entity_t reader) {
    std::vector<std::uint64_t> replies;  // reported after unlocking: the ping sends its next from on_reply_
    {
      std::lock_guard<std::mutex> lock(mutex_);
      take(e, reader, replies);
    }
    for (const std::uint64_t seq : replies) on_reply_(seq);
  }
  void take(const Endpoints& e, dds_entity_t reader, std::vector<std::uint64_t>& replies) {
    void* samples[8] = {nullptr};
    dds_sample_info_t infos[8];
    for (;;) {
      samples[0] = nullptr;
      const dds_return_t n = dds_take(reader, samples, infos, 8, 8);
      if (n <= 0) break;
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const auto* image = static_cast<const daisy_Image*>(samples[i]);
        if (pong_) {
          dds_write(e.writer, image);  // the loaned sample goes straight back out
        } else {
          replies.push_back(image->sequence_number);
        }
      }
      dds_return_loan(reader, samples, n);
    }
  }

  bool pong_;
  OnReply on_reply_;
  dds_entity_t domain_ = 0;  // 0: the domain is the other path's
  dds_entity_t participant_ = 0;
  std::mutex mutex_;
  std::vector<std::uint8_t> prepared_;
  Endpoints latency_;
  Endpoints throughput_;
};

}  // namespace

std::unique_ptr<Link> makeRawCycloneDdsLink(const LinkConfig& config, OnReply on_reply) {
  return std::make_unique<RawCycloneLink>(config, std::move(on_reply));
}

}  // namespace daisy::transport::bench
