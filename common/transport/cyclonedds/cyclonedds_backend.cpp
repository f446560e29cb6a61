// Cyclone DDS 0.10 backend (C API): one domain per domain id and process, configured from
// ParticipantOptions; participant, topic, writer and reader entities over the idlc types.

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <type_traits>

#include "transport/backend.hpp"
#include "transport/cyclonedds/cyclonedds_convert.hpp"
#include "transport/cyclonedds/cyclonedds_image_type.hpp"
#include "transport/cyclonedds/cyclonedds_qos.hpp"

namespace daisy::transport::detail {
namespace {

/// Cyclone allows one domain object per domain id and process: participants of one process share it.
/// A domain that other code of the process created with the Cyclone API (another DDS user in the
/// same process) is shared as it is: its configuration holds, and only its creator deletes it.
class DomainRegistry {
 public:
  static DomainRegistry& instance() {
    static DomainRegistry registry;
    return registry;
  }
  void acquire(std::uint32_t domain_id, const std::string& config) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = domains_.find(domain_id);
    if (it != domains_.end()) {
      if (it->second.config != config) {
        throw TransportError("cyclonedds: domain " + std::to_string(domain_id) +
                             " already exists in this process with other options");
      }
      ++it->second.users;
      return;
    }
    const dds_entity_t domain = dds_create_domain(domain_id, config.c_str());
    if (domain == DDS_RETCODE_PRECONDITION_NOT_MET) {
      std::fprintf(stderr,
                   "daisy transport: cyclonedds domain %u was created outside daisy in this process: "
                   "its configuration applies, not this participant's options\n",
                   static_cast<unsigned>(domain_id));
      domains_.emplace(domain_id, Entry{kForeignDomain, config, 1});
      return;
    }
    if (domain < 0) {
      throw TransportError("cyclonedds: dds_create_domain(" + std::to_string(domain_id) +
                           ") failed: " + dds_strretcode(domain));
    }
    domains_.emplace(domain_id, Entry{domain, config, 1});
  }
  void release(std::uint32_t domain_id) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = domains_.find(domain_id);
    if (it == domains_.end()) return;
    if (--it->second.users == 0) {
      if (it->second.domain != kForeignDomain) dds_delete(it->second.domain);
      domains_.erase(it);
    }
  }

 private:
  static constexpr dds_entity_t kForeignDomain = 0;
  struct Entry {
    dds_entity_t domain;
    std::string config;
    int users;
  };
  std::mutex mutex_;
  std::map<std::uint32_t, Entry> domains_;
};

struct QosHandle {
  dds_qos_t* qos = dds_create_qos();
  ~QosHandle() { dds_delete_qos(qos); }
};

InstanceState toInstanceState(dds_instance_state_t state) {
  if (state == DDS_IST_NOT_ALIVE_DISPOSED) return InstanceState::kDisposed;
  if (state == DDS_IST_NOT_ALIVE_NO_WRITERS) return InstanceState::kNoWriters;
  return InstanceState::kAlive;
}

class CycloneParticipant;

template <class T>
class CycloneWriter final : public WriterBackend {
 public:
  using C = typename cyclonedds::CycloneTypes<T>::Type;
  CycloneWriter(std::shared_ptr<CycloneParticipant> owner, dds_entity_t topic, const ddsi_sertype* type,
                dds_entity_t writer)
      : owner_(std::move(owner)), topic_(topic), type_(type), writer_(writer) {}
  ~CycloneWriter() override {
    dds_delete(writer_);
    dds_delete(topic_);
  }
  bool write(void* message, bool may_move) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if constexpr (std::is_same_v<T, msg::Image>) {
      // daisy's Image type: the pixels go out of the message's own vector (moved when allowed).
      msg::Image& image = *static_cast<msg::Image*>(message);
      ddsi_serdata* serdata = cyclonedds::imageSerdata(type_, may_move ? std::move(image) : msg::Image(image));
      return serdata != nullptr && dds_writecdr(writer_, serdata) == DDS_RETCODE_OK;
    }
    C sample{};
    cyclonedds::toCyclone(*static_cast<const T*>(message), sample, scratch_);
    return dds_write(writer_, &sample) == DDS_RETCODE_OK;
  }
  bool dispose(const void* message) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (MessageTraits<T>::kKeyCount == 0) return false;
    C sample{};
    cyclonedds::toCyclone(*static_cast<const T*>(message), sample, scratch_);
    return dds_dispose(writer_, &sample) == DDS_RETCODE_OK;
  }
  bool unregisterInstance(const void* message) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (MessageTraits<T>::kKeyCount == 0) return false;
    C sample{};
    cyclonedds::toCyclone(*static_cast<const T*>(message), sample, scratch_);
    return dds_unregister_instance(writer_, &sample) == DDS_RETCODE_OK;
  }
  int matchedReaders() const override {
    dds_publication_matched_status_t status{};
    if (dds_get_publication_matched_status(writer_, &status) != DDS_RETCODE_OK) return 0;
    return static_cast<int>(status.current_count);
  }

 private:
  std::shared_ptr<CycloneParticipant> owner_;
  dds_entity_t topic_;
  const ddsi_sertype* type_;  // Image only: daisy's Image type of the topic
  dds_entity_t writer_;
  std::mutex mutex_;
  cyclonedds::CycloneScratch scratch_;
};

template <class T>
class CycloneReader final : public ReaderBackend {
 public:
  using C = typename cyclonedds::CycloneTypes<T>::Type;
  CycloneReader(std::shared_ptr<CycloneParticipant> owner, SampleSink sink)
      : owner_(std::move(owner)), sink_(std::move(sink)) {}
  ~CycloneReader() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closing_ = true;
    }
    if (reader_ > 0) dds_delete(reader_);  // waits for a running listener
    if (topic_ > 0) dds_delete(topic_);
  }
  void attach(dds_entity_t topic, dds_entity_t reader) {
    topic_ = topic;
    reader_ = reader;
  }
  static void onDataAvailable(dds_entity_t reader, void* arg) {
    static_cast<CycloneReader*>(arg)->drain(reader);
  }
  void drain(dds_entity_t reader) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (closing_) return;
    if constexpr (std::is_same_v<T, msg::Image>) {
      drainSerialized(reader);
      return;
    }
    constexpr int kBatch = 16;
    void* samples[kBatch] = {nullptr};
    dds_sample_info_t infos[kBatch];
    for (;;) {
      samples[0] = nullptr;
      const dds_return_t n = dds_take(reader, samples, infos, kBatch, kBatch);
      if (n <= 0) break;
      for (dds_return_t i = 0; i < n; ++i) {
        T message;
        cyclonedds::fromCyclone(*static_cast<const C*>(samples[i]), message);
        sink_(&message, sampleInfoOf(infos[i]));
      }
      dds_return_loan(reader, samples, n);
      if (n < kBatch) break;
    }
  }
  /// Images arrive as daisy's Image type (cyclonedds_image_type.hpp): their pixels move out.
  void drainSerialized(dds_entity_t reader) {
    constexpr int kBatch = 16;
    ddsi_serdata* samples[kBatch];
    dds_sample_info_t infos[kBatch];
    for (;;) {
      const dds_return_t n = dds_takecdr(reader, samples, kBatch, infos, DDS_ANY_STATE);
      if (n <= 0) break;
      for (dds_return_t i = 0; i < n; ++i) {
        T message;
        // Cyclone read every received image into the type; a sample it could not read never got here.
        if (!infos[i].valid_data || cyclonedds::imageFromSerdata(samples[i], message)) {
          sink_(&message, sampleInfoOf(infos[i]));
        }
        ddsi_serdata_unref(samples[i]);
      }
      if (n < kBatch) break;
    }
  }
  static SampleInfo sampleInfoOf(const dds_sample_info_t& in) {
    SampleInfo info;
    info.valid_data = in.valid_data;
    info.instance_state = toInstanceState(in.instance_state);
    info.source_stamp_ns = in.source_timestamp;
    return info;
  }
  int matchedWriters() const override {
    dds_subscription_matched_status_t status{};
    if (dds_get_subscription_matched_status(reader_, &status) != DDS_RETCODE_OK) return 0;
    return static_cast<int>(status.current_count);
  }

 private:
  std::shared_ptr<CycloneParticipant> owner_;
  SampleSink sink_;
  dds_entity_t topic_ = 0;
  dds_entity_t reader_ = 0;
  std::mutex mutex_;
  bool closing_ = false;
};

class CycloneParticipant final : public ParticipantBackend,
                                 public std::enable_shared_from_this<CycloneParticipant> {
 public:
  explicit CycloneParticipant(const ParticipantOptions& options) : domain_id_(options.domain_id) {
    DomainRegistry::instance().acquire(domain_id_, cyclonedds::configXml(options));
    QosHandle qos;
    dds_qset_entity_name(qos.qos, options.name.c_str());
    participant_ = dds_create_participant(domain_id_, qos.qos, nullptr);
    if (participant_ < 0) {
      DomainRegistry::instance().release(domain_id_);
      throw TransportError(std::string("cyclonedds: dds_create_participant failed: ") +
                           dds_strretcode(participant_));
    }
  }
  ~CycloneParticipant() override {
    dds_delete(participant_);
    DomainRegistry::instance().release(domain_id_);
  }

  std::unique_ptr<WriterBackend> createWriter(MessageType type, const std::string& topic,
                                              const Qos& qos) override {
    return visitMessageType(
        type,
        [&](auto tag) -> std::unique_ptr<WriterBackend> {
          return makeWriter<typename decltype(tag)::Type>(topic, qos);
        },
        []() -> std::unique_ptr<WriterBackend> { throw TransportError("cyclonedds: unknown message type"); });
  }

  std::unique_ptr<ReaderBackend> createReader(MessageType type, const std::string& topic, const Qos& qos,
                                              SampleSink sink) override {
    return visitMessageType(
        type,
        [&](auto tag) -> std::unique_ptr<ReaderBackend> {
          return makeReader<typename decltype(tag)::Type>(topic, qos, std::move(sink));
        },
        []() -> std::unique_ptr<ReaderBackend> { throw TransportError("cyclonedds: unknown message type"); });
  }

 private:
  /// Image topics are of daisy's Image type (`type`), all others of the idlc type.
  template <class T>
  dds_entity_t makeTopic(const std::string& name, const ddsi_sertype** type) {
    dds_entity_t topic;
    if constexpr (std::is_same_v<T, msg::Image>) {
      topic = cyclonedds::createImageTopic(participant_, name, type);
    } else {
      topic = dds_create_topic(participant_, cyclonedds::CycloneTypes<T>::descriptor(), name.c_str(), nullptr, nullptr);
      *type = nullptr;
    }
    if (topic < 0) {
      throw TransportError("cyclonedds: dds_create_topic(" + name + ") failed: " + dds_strretcode(topic));
    }
    return topic;
  }

  template <class T>
  std::unique_ptr<WriterBackend> makeWriter(const std::string& name, const Qos& qos) {
    const ddsi_sertype* type = nullptr;
    const dds_entity_t topic = makeTopic<T>(name, &type);
    QosHandle q;
    cyclonedds::applyQos(qos, q.qos, true);
    const dds_entity_t writer = dds_create_writer(participant_, topic, q.qos, nullptr);
    if (writer < 0) {
      dds_delete(topic);
      throw TransportError("cyclonedds: dds_create_writer(" + name + ") failed: " + dds_strretcode(writer));
    }
    return std::make_unique<CycloneWriter<T>>(shared_from_this(), topic, type, writer);
  }

  template <class T>
  std::unique_ptr<ReaderBackend> makeReader(const std::string& name, const Qos& qos, SampleSink sink) {
    const ddsi_sertype* type = nullptr;
    const dds_entity_t topic = makeTopic<T>(name, &type);
    auto reader = std::make_unique<CycloneReader<T>>(shared_from_this(), std::move(sink));
    QosHandle q;
    cyclonedds::applyQos(qos, q.qos, false);
    dds_listener_t* listener = dds_create_listener(reader.get());
    dds_lset_data_available(listener, &CycloneReader<T>::onDataAvailable);
    const dds_entity_t dr = dds_create_reader(participant_, topic, q.qos, listener);
    dds_delete_listener(listener);
    if (dr < 0) {
      dds_delete(topic);
      throw TransportError("cyclonedds: dds_create_reader(" + name + ") failed: " + dds_strretcode(dr));
    }
    reader->attach(topic, dr);
    return reader;
  }

  std::uint32_t domain_id_;
  dds_entity_t participant_ = 0;
};

}  // namespace

std::shared_ptr<ParticipantBackend> createCycloneDdsParticipant(const ParticipantOptions& options) {
  return std::make_shared<CycloneParticipant>(options);
}

}  // namespace daisy::transport::detail
