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

class RawFastLink final : public Link, public dds::DataReaderListener {
 public:
  RawFastLink(const LinkConfig& config, OnReply on_reply) : pong_(config.pong), on_reply_(std::move(on_reply)) {
    auto* factory = dds::DomainParticipantFactory::get_instance();
    participant_ = factory->create_participant(config.domain,
                                               fastdds::participantQos(ParticipantOptions::loopback(config.backend, config.domain)));
    if (participant_ == nullptr) throw std::runtime_error("raw fastdds: create_participant failed");
    dds::TypeSupport type(new ::daisy::ImagePubSubType());
    type.register_type(participant_);
    auto* ping = participant_->create_topic(kPingTopic, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    auto* pong = participant_->create_topic(kPongTopic, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    auto* publisher = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    auto* subscriber = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    writer_ = publisher->create_datawriter(pong_ ? pong : ping, fastdds::writerQos(benchQos()));
    reader_ = subscriber->create_datareader(pong_ ? ping : pong, fastdds::readerQos(benchQos()), this,
                                            dds::StatusMask::data_available());
    if (writer_ == nullptr || reader_ == nullptr) throw std::runtime_error("raw fastdds: endpoints failed");
  }
  ~RawFastLink() override {
    reader_->set_listener(nullptr);
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  void on_data_available(dds::DataReader* reader) override {
    std::vector<std::uint64_t> replies;  // reported after unlocking: the ping sends its next from on_reply_
    {
      std::lock_guard<std::mutex> lock(mutex_);
      dds::SampleInfo info;
      while (reader->take_next_sample(&received_, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        if (pong_) {
          writer_->write(&received_);
        } else {
          replies.push_back(received_.sequence_number());
        }
      }
    }
    for (const std::uint64_t seq : replies) on_reply_(seq);
  }

  bool matched() const override {
    dds::PublicationMatchedStatus p;
    dds::SubscriptionMatchedStatus s;
    writer_->get_publication_matched_status(p);
    reader_->get_subscription_matched_status(s);
    return p.current_count > 0 && s.current_count > 0;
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
    received_ = prepared_;
  }
  bool send(std::uint64_t sequence, bool reuse_reply) override {
    std::lock_guard<std::mutex> lock(mutex_);
    ::daisy::Image& out = reuse_reply ? received_ : prepared_;
    out.sequence_number(sequence);
    return writer_->write(&out);
  }

 private:
  bool pong_;
  OnReply on_reply_;
  dds::DomainParticipant* participant_ = nullptr;
  dds::DataWriter* writer_ = nullptr;
  dds::DataReader* reader_ = nullptr;
  std::mutex mutex_;
  ::daisy::Image prepared_;
  ::daisy::Image received_;
};

}  // namespace

std::unique_ptr<Link> makeRawFastDdsLink(const LinkConfig& config, OnReply on_reply) {
  return std::make_unique<RawFastLink>(config, std::move(on_reply));
}

}  // namespace daisy::transport::bench
