// Fast DDS 2.9 backend: DomainParticipant, DataWriter and DataReader over the fastddsgen types.

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <algorithm>
#include <map>
#include <mutex>
#include <type_traits>

#include "transport/backend.hpp"
#include "transport/fastdds/fastdds_convert.hpp"
#include "transport/fastdds/fastdds_qos.hpp"
#include "transport/pixel_buffer_pool.hpp"

namespace daisy::transport::detail {
namespace {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

InstanceState toInstanceState(dds::InstanceStateKind kind) {
  if (kind == dds::NOT_ALIVE_DISPOSED_INSTANCE_STATE) return InstanceState::kDisposed;
  if (kind == dds::NOT_ALIVE_NO_WRITERS_INSTANCE_STATE) return InstanceState::kNoWriters;
  return InstanceState::kAlive;
}

/// Keys of at most 16 bytes travel as their big-endian CDR bytes in the instance handle
/// (fastddsgen getKey); all daisy keys are uint64, so the handle gives the key back.
KeyValue keyFromHandle(const dds::InstanceHandle_t& handle) {
  KeyValue key{0, 0};
  for (std::size_t k = 0; k < 2; ++k) {
    std::uint64_t v = 0;
    for (std::size_t b = 0; b < 8; ++b) v = (v << 8) | handle.value[8 * k + b];
    key[k] = v;
  }
  return key;
}

class FastParticipant;

template <class T>
class FastWriter final : public WriterBackend {
 public:
  using Fast = typename fastdds::FastTypes<T>::Type;
  FastWriter(std::shared_ptr<FastParticipant> owner, dds::Publisher* publisher, dds::DataWriter* writer,
             std::shared_ptr<PixelBufferPool> pixel_pool)
      : owner_(std::move(owner)), publisher_(publisher), writer_(writer), pixel_pool_(std::move(pixel_pool)) {}
  ~FastWriter() override { publisher_->delete_datawriter(writer_); }

  bool write(void* message, bool may_move) override {
    std::lock_guard<std::mutex> lock(mutex_);
    try {
      T& m = *static_cast<T*>(message);
      if (may_move) {
        fastdds::toFast(std::move(m), sample_);
      } else {
        fastdds::toFast(static_cast<const T&>(m), sample_);
      }
      const bool written = writer_->write(&sample_);
      // Serialized by now: the pixels of an image moved in go back to the pool for a reader.
      if constexpr (std::is_same_v<T, msg::Image>) {
        if (may_move) pixel_pool_->give(std::move(sample_.pixels()));
      }
      return written;
    } catch (...) {
      return false;
    }
  }
  bool dispose(const void* message) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (MessageTraits<T>::kKeyCount == 0) return false;
    fastdds::toFast(*static_cast<const T*>(message), sample_);
    return writer_->dispose(&sample_, dds::HANDLE_NIL) == ReturnCode_OK();
  }
  bool unregisterInstance(const void* message) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (MessageTraits<T>::kKeyCount == 0) return false;
    fastdds::toFast(*static_cast<const T*>(message), sample_);
    return writer_->unregister_instance(&sample_, dds::HANDLE_NIL) == ReturnCode_OK();
  }
  int matchedReaders() const override {
    dds::PublicationMatchedStatus status;
    writer_->get_publication_matched_status(status);
    return status.current_count;
  }

 private:
  static eprosima::fastrtps::types::ReturnCode_t ReturnCode_OK() {
    return eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }
  std::shared_ptr<FastParticipant> owner_;
  dds::Publisher* publisher_;
  dds::DataWriter* writer_;
  std::shared_ptr<PixelBufferPool> pixel_pool_;
  std::mutex mutex_;
  Fast sample_;
};

template <class T>
class FastReader final : public ReaderBackend, public dds::DataReaderListener {
 public:
  using Fast = typename fastdds::FastTypes<T>::Type;
  FastReader(std::shared_ptr<FastParticipant> owner, dds::Subscriber* subscriber, SampleSink sink,
             std::shared_ptr<PixelBufferPool> pixel_pool)
      : owner_(std::move(owner)), subscriber_(subscriber), sink_(std::move(sink)), pixel_pool_(std::move(pixel_pool)) {}
  ~FastReader() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closing_ = true;
    }
    if (reader_ != nullptr) {
      reader_->set_listener(nullptr);
      subscriber_->delete_datareader(reader_);
    }
  }
  void attach(dds::DataReader* reader) { reader_ = reader; }

  void on_data_available(dds::DataReader* reader) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (closing_) return;
    dds::SampleInfo info;
    for (;;) {
      try {
        if (reader->take_next_sample(&sample_, &info) != ReturnCode_t::RETCODE_OK) break;
      } catch (...) {
        // Deserialisation cannot throw (GuardedTopicType); anything else ends this round rather than
        // taking the same change again and again.
        break;
      }
      T message;
      SampleInfo out;
      out.valid_data = info.valid_data;
      out.instance_state = toInstanceState(info.instance_state);
      out.source_stamp_ns = info.source_timestamp.to_ns();
      if (info.valid_data) {
        fastdds::fromFast(sample_, message);
      } else {
        MessageTraits<T>::setKey(message, keyFromHandle(info.instance_handle));
      }
      sink_(&message, out);
      // Pixels the callback left in place (it read the image, or validation dropped it) decode
      // the next image.
      if constexpr (std::is_same_v<T, msg::Image>) pixel_pool_->give(std::move(message.pixels));
    }
  }

  int matchedWriters() const override {
    dds::SubscriptionMatchedStatus status;
    reader_->get_subscription_matched_status(status);
    return status.current_count;
  }

 private:
  using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
  std::shared_ptr<FastParticipant> owner_;
  dds::Subscriber* subscriber_;
  dds::DataReader* reader_ = nullptr;
  SampleSink sink_;
  std::shared_ptr<PixelBufferPool> pixel_pool_;
  std::mutex mutex_;
  bool closing_ = false;
  Fast sample_;
};

class FastParticipant final : public ParticipantBackend,
                              public std::enable_shared_from_this<FastParticipant> {
 public:
  explicit FastParticipant(const ParticipantOptions& options) {
    const dds::DomainParticipantQos pqos = fastdds::participantQos(options);
    auto* factory = dds::DomainParticipantFactory::get_instance();
    participant_ = factory->create_participant(options.domain_id, pqos);
    if (participant_ == nullptr) {
      throw TransportError("fastdds: create_participant failed for domain " + std::to_string(options.domain_id));
    }
    publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    if (publisher_ == nullptr || subscriber_ == nullptr) {
      throw TransportError("fastdds: create_publisher/create_subscriber failed");
    }
  }

  ~FastParticipant() override {
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  std::unique_ptr<WriterBackend> createWriter(MessageType type, const std::string& topic,
                                              const Qos& qos) override {
    return visitMessageType(
        type,
        [&](auto tag) -> std::unique_ptr<WriterBackend> {
          return makeWriter<typename decltype(tag)::Type>(topic, qos);
        },
        []() -> std::unique_ptr<WriterBackend> { throw TransportError("fastdds: unknown message type"); });
  }

  std::unique_ptr<ReaderBackend> createReader(MessageType type, const std::string& topic, const Qos& qos,
                                              SampleSink sink) override {
    return visitMessageType(
        type,
        [&](auto tag) -> std::unique_ptr<ReaderBackend> {
          return makeReader<typename decltype(tag)::Type>(topic, qos, std::move(sink));
        },
        []() -> std::unique_ptr<ReaderBackend> { throw TransportError("fastdds: unknown message type"); });
  }

 private:
  template <class T>
  dds::Topic* topicFor(const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string type_name = MessageTraits<T>::kTypeName;
    if (types_.count(type_name) == 0) {
      dds::TypeSupport support(makeTopicType<T>(pixel_pool_));
      if (support.register_type(participant_) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
        throw TransportError("fastdds: register_type failed for " + type_name);
      }
      types_.emplace(type_name, support);
    }
    auto it = topics_.find(name);
    if (it != topics_.end()) {
      if (it->second->get_type_name() != type_name) {
        throw TransportError("fastdds: topic " + name + " already has type " + it->second->get_type_name());
      }
      return it->second;
    }
    dds::Topic* topic = participant_->create_topic(name, type_name, dds::TOPIC_QOS_DEFAULT);
    if (topic == nullptr) throw TransportError("fastdds: create_topic failed for " + name);
    topics_.emplace(name, topic);
    return topic;
  }

  template <class T>
  static eprosima::fastdds::dds::TopicDataType* makeTopicType(std::shared_ptr<PixelBufferPool> pixel_pool) {
    if constexpr (std::is_same_v<T, msg::Image>) {
      return new fastdds::ImageTopicType(std::move(pixel_pool));
    } else {
      return new fastdds::GuardedTopicType<typename fastdds::FastTypes<T>::PubSubType>();
    }
  }

  template <class T>
  std::unique_ptr<WriterBackend> makeWriter(const std::string& name, const Qos& qos) {
    dds::Topic* topic = topicFor<T>(name);
    dds::DataWriter* writer = publisher_->create_datawriter(topic, fastdds::writerQos(qos));
    if (writer == nullptr) throw TransportError("fastdds: create_datawriter failed for " + name);
    return std::make_unique<FastWriter<T>>(shared_from_this(), publisher_, writer, pixel_pool_);
  }

  template <class T>
  std::unique_ptr<ReaderBackend> makeReader(const std::string& name, const Qos& qos, SampleSink sink) {
    dds::Topic* topic = topicFor<T>(name);
    auto reader = std::make_unique<FastReader<T>>(shared_from_this(), subscriber_, std::move(sink), pixel_pool_);
    dds::DataReader* dr = subscriber_->create_datareader(topic, fastdds::readerQos(qos), reader.get(),
                                                         dds::StatusMask::data_available());
    if (dr == nullptr) throw TransportError("fastdds: create_datareader failed for " + name);
    reader->attach(dr);
    return reader;
  }

  std::shared_ptr<PixelBufferPool> pixel_pool_ = std::make_shared<PixelBufferPool>();
  dds::DomainParticipant* participant_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, dds::TypeSupport> types_;
  std::map<std::string, dds::Topic*> topics_;
};

}  // namespace

std::shared_ptr<ParticipantBackend> createFastDdsParticipant(const ParticipantOptions& options) {
  return std::make_shared<FastParticipant>(options);
}

}  // namespace daisy::transport::detail
