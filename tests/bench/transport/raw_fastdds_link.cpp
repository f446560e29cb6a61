// The raw Fast DDS path: DomainParticipant / DataWriter / DataReader over the fastddsgen type,
// configured exactly as daisy configures them (transport/fastdds/fastdds_qos.hpp).

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <mutex>
#include <vector>
#include <stdexcept>

#include "bench_link.hpp"
#include "daisyPubSubTypes.h"
#include "transport/fastdds/fastdds_qos.hpp"

namespace daisy::transport::bench {
namespace {

namespace dds = eprosima::fastdds::dds;

class RawFastLink final : public Link {
 public:
  RawFastLink(const LinkConfig& config, OnReply on_reply) : pong_(config.pong), on_reply_(std::move(on_reply)) {
    auto* factory = dds::DomainParticipantFactory::get_instance();
    participant_ = factory->create_participant(config.domain,
                                               fastdds::participantQos(ParticipantOptions::loopback(config.backend, config.domain)));
    if (participant_ == nullptr) throw std::runtime_error("raw fastdds: create_participant failed");
    dds::TypeSupport type(new ::daisy::ImagePubSubType());
    type.register_type(participant_);
    auto* publisher = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    auto* subscriber = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    for (const Channel channel : kChannels) {
      Endpoints& e = endpoints(channel);
      e.link = this;
      auto* ping = participant_->create_topic(pingTopic(config, channel), type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
      auto* pong = participant_->create_topic(pongTopic(config, channel), type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
      e.writer = publisher->create_datawriter(pong_ ? pong : ping, fastdds::writerQos(benchQos(channel)));
      e.reader = subscriber->create_datareader(pong_ ? ping : pong, fastdds::readerQos(benchQos(channel)), &e,
                                               dds::StatusMask::data_available());
      if (e.writer == nullptr || e.reader == nullptr) throw std::runtime_error("raw fastdds: endpoints failed");
    }
  }
  ~RawFastLink() override {
    for (const Channel channel : kChannels) endpoints(channel).reader->set_listener(nullptr);
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  bool matched() const override {
    for (const Endpoints* e : {&latency_, &throughput_}) {
      dds::PublicationMatchedStatus p;
      dds::SubscriptionMatchedStatus s;
      e->writer->get_publication_matched_status(p);
      e->reader->get_subscription_matched_status(s);
      if (p.current_count == 0 || s.current_count == 0) return false;
    }
    return true;
  }
  void resize(std::size_t bytes) override {
    std::lock_guard<std::mutex> lock(mutex_);
    prepared_.camera_id(1);
    prepared_.stamp_ns(1);
    prepared_.width_px(static_cast<std::uint32_t>(bytes));
    prepared_.height_px(1);
    prepared_.step_bytes(static_cast<std::uint32_t>(bytes));
    prepared_.encoding("mono8");
    prepared_.pixels().assign(bytes, 0x5a);
    latency_.received = prepared_;
  }
  bool send(Channel channel, std::uint64_t sequence) override {
    std::lock_guard<std::mutex> lock(mutex_);
    ::daisy::Image& out = channel == Channel::kLatency ? latency_.received : prepared_;
    out.sequence_number(sequence);
    return endpoints(channel).writer->write(&out);
  }

 private:
  /// One channel; the latency channel's last reply is the next ping.
  struct Endpoints final : public dds::DataReaderListener {
    void on_data_available(dds::DataReader* reader) override { link->drain(*this, reader); }
    RawFastLink* link = nullptr;
    dds::DataWriter* writer = nullptr;
    dds::DataReader* reader = nullptr;
    ::daisy::Image received;
  };

  Endpoints& endpoints(Channel channel) { return channel == Channel::kLatency ? latency_ : throughput_; }

  void drain(Endpoints& e, dds::DataReader* reader) {
    std::vector<std::uint64_t> replies;  // reported after unlocking: the ping sends its next from on_reply_
    {
      std::lock_guard<std::mutex> lock(mutex_);
      dds::SampleInfo info;
      while (reader->take_next_sample(&e.received, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        if (pong_) {
          e.writer->write(&e.received);
        } else {
          replies.push_back(e.received.sequence_number());
        }
      }
    }
    for (const std::uint64_t seq : replies) on_reply_(seq);
  }

  bool pong_;
  OnReply on_reply_;
  dds::DomainParticipant* participant_ = nullptr;
  std::mutex mutex_;
  ::daisy::Image prepared_;
  Endpoints latency_;
  Endpoints throughput_;
};

}  // namespace

std::unique_ptr<Link> makeRawFastDdsLink(const LinkConfig& config, OnReply on_reply) {
  return std::make_unique<RawFastLink>(config, std::move(on_reply));
}

}  // namespace daisy::transport::bench
