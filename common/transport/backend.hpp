#pragma once
/// The interface each vendor backend implements, over type-erased plain messages. Services use
/// transport/participant.hpp; only the backends and the typed wrappers use this header.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "transport/message_traits.hpp"
#include "transport/options.hpp"
#include "transport/qos.hpp"

namespace daisy::transport {

/// The state of a sample's instance, as both vendors report it.
enum class InstanceState : std::uint8_t {
  kAlive,
  kDisposed,   ///< a writer disposed the instance
  kNoWriters,  ///< every writer unregistered the instance (or went away)
};

/// What came with a sample. A sample without valid_data announces an instance state change: only
/// its key fields are set.
struct SampleInfo {
  InstanceState instance_state = InstanceState::kAlive;
  bool valid_data = true;
  std::int64_t source_stamp_ns = 0;  ///< the writer's timestamp
};

namespace detail {

/// Receives each sample: `message` points to a plain message of the reader's type, which the
/// sink may move from. Called on a vendor thread; must not throw.
using SampleSink = std::function<void(void* message, const SampleInfo& info)>;

class WriterBackend {
 public:
  virtual ~WriterBackend() = default;
  /// `message` points to a plain message; with may_move its buffers may be moved out.
  virtual bool write(void* message, bool may_move) = 0;
  virtual bool dispose(const void* message) = 0;
  virtual bool unregisterInstance(const void* message) = 0;
  virtual int matchedReaders() const = 0;
};

class ReaderBackend {
 public:
  virtual ~ReaderBackend() = default;
  virtual int matchedWriters() const = 0;
};

class ParticipantBackend {
 public:
  virtual ~ParticipantBackend() = default;
  virtual std::unique_ptr<WriterBackend> createWriter(MessageType type, const std::string& topic,
                                                      const Qos& qos) = 0;
  /// The reader calls `sink` for every sample until it is destroyed; destruction waits for a
  /// running call to end.
  virtual std::unique_ptr<ReaderBackend> createReader(MessageType type, const std::string& topic,
                                                      const Qos& qos, SampleSink sink) = 0;
};

/// Throw TransportError on failure. Defined only when the backend is built.
std::shared_ptr<ParticipantBackend> createFastDdsParticipant(const ParticipantOptions& options);
std::shared_ptr<ParticipantBackend> createCycloneDdsParticipant(const ParticipantOptions& options);

}  // namespace detail
}  // namespace daisy::transport
