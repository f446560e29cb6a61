#pragma once
/// daisy's DDS API: a Participant for one domain, typed Writers and Readers of the plain message
/// structs in transport/messages.hpp. The vendor (Fast DDS or Cyclone DDS) is chosen at run time.
///
///   auto participant = Participant(options);                       // throws TransportError
///   auto writer = participant.createWriter<msg::VehiclePose>(topics::kVehiclePose);
///   writer.write(pose);
///   auto reader = participant.createReader<msg::VehiclePose>(topics::kVehiclePose,
///       [](const Sample<msg::VehiclePose>& s) { ... });            // called on a DDS thread
///
/// Every received sample is validated (transport/validation.hpp); bad ones are dropped, counted in
/// Reader::stats() and logged at most once a second per reader. Callbacks never see them.

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "transport/backend.hpp"
#include "transport/message_traits.hpp"
#include "transport/messages.hpp"
#include "transport/options.hpp"
#include "transport/qos.hpp"
#include "transport/validation.hpp"

namespace daisy::transport {

/// A received message and its info.
template <class T>
struct Sample {
  T data;
  SampleInfo info;
};

/// Counters of one reader. received = delivered + dropped.
struct ReaderStats {
  std::uint64_t received = 0;
  std::uint64_t delivered = 0;   ///< handed to the callback or queued for take()
  std::uint64_t dropped = 0;     ///< sum of dropped_by_reason
  std::uint64_t callback_errors = 0;  ///< callbacks that threw (the exception is swallowed)
  std::array<std::uint64_t, kDropReasonCount> dropped_by_reason{};
  std::uint64_t droppedFor(DropReason reason) const {
    return dropped_by_reason[static_cast<std::size_t>(reason)];
  }
};

namespace detail {
bool waitUntil(const std::function<bool()>& condition, std::chrono::milliseconds timeout);
}

/// Writes one message type on one topic.
template <class T>
class Writer {
 public:
  Writer(std::unique_ptr<detail::WriterBackend> backend, std::string topic)
      : backend_(std::move(backend)), topic_(std::move(topic)) {}

  /// Publishes a copy of `message`. False if the vendor refused (e.g. a reliable history stayed
  /// full longer than Qos::max_blocking_ms, or a bounded sequence is too long).
  bool write(const T& message) { return backend_->write(const_cast<T*>(&message), false); }
  /// Publishes `message`, moving its large buffers (image pixels) instead of copying them.
  bool write(T&& message) { return backend_->write(&message, true); }
  /// Disposes the instance whose key fields `key_holder` carries.
  bool dispose(const T& key_holder) { return backend_->dispose(&key_holder); }
  /// Unregisters the instance whose key fields `key_holder` carries (no dispose).
  bool unregisterInstance(const T& key_holder) { return backend_->unregisterInstance(&key_holder); }
  int matchedReaders() const { return backend_->matchedReaders(); }
  /// Waits until at least `count` readers matched; false on timeout.
  bool waitForReaders(int count, std::chrono::milliseconds timeout) const {
    return detail::waitUntil([&] { return matchedReaders() >= count; }, timeout);
  }
  const std::string& topic() const { return topic_; }

 private:
  std::unique_ptr<detail::WriterBackend> backend_;
  std::string topic_;
};

/// Reads one message type on one topic: either through a callback (called on a DDS thread) or by
/// take() from a bounded queue.
template <class T>
class Reader {
 public:
  using Callback = std::function<void(Sample<T>&&)>;

  /// Samples queued for take(), oldest first, at most `max`.
  std::vector<Sample<T>> take(std::size_t max = std::numeric_limits<std::size_t>::max()) {
    std::lock_guard<std::mutex> lock(state_->mutex);
    std::vector<Sample<T>> out;
    while (!state_->queue.empty() && out.size() < max) {
      out.push_back(std::move(state_->queue.front()));
      state_->queue.pop_front();
    }
    return out;
  }
  /// Waits until take() has something; false on timeout.
  bool waitForSample(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(state_->mutex);
    return state_->cv.wait_for(lock, timeout, [&] { return !state_->queue.empty(); });
  }
  ReaderStats stats() const { return state_->stats(); }
  /// The counters as a function that stays valid after the reader is gone (for heartbeats).
  std::function<ReaderStats()> statsSource() const {
    return [state = state_] { return state->stats(); };
  }
  int matchedWriters() const { return backend_->matchedWriters(); }
  bool waitForWriters(int count, std::chrono::milliseconds timeout) const {
    return detail::waitUntil([&] { return matchedWriters() >= count; }, timeout);
  }
  const std::string& topic() const { return topic_; }

 private:
  friend class Participant;
  struct State {
    std::mutex mutex;
    std::condition_variable cv;
    std::deque<Sample<T>> queue;
    std::size_t queue_capacity = 256;
    Callback callback;
    std::string topic;
    std::atomic<std::uint64_t> received{0};
    std::atomic<std::uint64_t> delivered{0};
    std::atomic<std::uint64_t> callback_errors{0};
    std::array<std::atomic<std::uint64_t>, kDropReasonCount> dropped{};
    std::atomic<std::int64_t> last_log_ns{0};

    ReaderStats stats() const {
      ReaderStats s;
      s.received = received.load();
      s.delivered = delivered.load();
      s.callback_errors = callback_errors.load();
      for (std::size_t i = 0; i < kDropReasonCount; ++i) {
        s.dropped_by_reason[i] = dropped[i].load();
        s.dropped += s.dropped_by_reason[i];
      }
      return s;
    }

    void drop(DropReason reason) {
      dropped[static_cast<std::size_t>(reason)].fetch_add(1);
      const auto now = std::chrono::steady_clock::now().time_since_epoch().count();
      auto last = last_log_ns.load();
      if (now - last > 1'000'000'000 && last_log_ns.compare_exchange_strong(last, now)) {
        std::fprintf(stderr, "daisy transport: %s: dropped a %s sample: %.*s\n", topic.c_str(),
                     MessageTraits<T>::kTypeName, static_cast<int>(dropReasonName(reason).size()),
                     dropReasonName(reason).data());
      }
    }

    void onSample(T& message, const SampleInfo& info) noexcept {
      received.fetch_add(1);
      if (info.valid_data) {
        const Validation v = validateMessage(message);
        if (!v.ok) {
          drop(v.reason);
          return;
        }
      }
      delivered.fetch_add(1);
      if (callback) {
        try {
          callback(Sample<T>{std::move(message), info});
        } catch (...) {
          callback_errors.fetch_add(1);
        }
        return;
      }
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (queue.size() >= queue_capacity) {
          queue.pop_front();
          delivered.fetch_sub(1);
          drop(DropReason::kQueueOverflow);
        }
        queue.push_back(Sample<T>{std::move(message), info});
      }
      cv.notify_all();
    }
  };

  Reader(std::shared_ptr<State> state, std::string topic)
      : state_(std::move(state)), topic_(std::move(topic)) {}

  std::shared_ptr<State> state_;
  std::unique_ptr<detail::ReaderBackend> backend_;  // destroyed first: stops callbacks
  std::string topic_;

 public:
  Reader(Reader&&) noexcept = default;
  Reader& operator=(Reader&& other) noexcept {
    backend_ = std::move(other.backend_);
    state_ = std::move(other.state_);
    topic_ = std::move(other.topic_);
    return *this;
  }
  ~Reader() { backend_.reset(); }
};

/// One DDS domain participant of the chosen backend.
class Participant {
 public:
  /// Joins `options.domain_id` with `options.backend`. Throws TransportError naming the bad
  /// option or the vendor call that failed. Fast DDS leaves shared memory out, with one line on
  /// stderr, when /dev/shm cannot hold it (transport/shared_memory_budget.hpp).
  explicit Participant(const ParticipantOptions& options);

  template <class T>
  Writer<T> createWriter(const std::string& topic, const Qos& qos = defaultQos<T>()) {
    return Writer<T>(backend_->createWriter(MessageTraits<T>::kType, topic, qos), topic);
  }

  /// With a callback, every valid sample goes to it on a DDS thread; without, samples queue for
  /// take() (at most `queue_capacity`, the oldest dropped and counted as kQueueOverflow).
  template <class T>
  Reader<T> createReader(const std::string& topic, typename Reader<T>::Callback callback = {},
                         const Qos& qos = defaultQos<T>(), std::size_t queue_capacity = 256) {
    auto state = std::make_shared<typename Reader<T>::State>();
    state->callback = std::move(callback);
    state->queue_capacity = queue_capacity == 0 ? 1 : queue_capacity;
    state->topic = topic;
    Reader<T> reader(state, topic);
    reader.backend_ = backend_->createReader(
        MessageTraits<T>::kType, topic, qos,
        [state](void* message, const SampleInfo& info) { state->onSample(*static_cast<T*>(message), info); });
    return reader;
  }

  Backend backend() const { return options_.backend; }
  /// The options in effect (shared_memory false when /dev/shm could not hold it).
  const ParticipantOptions& options() const { return options_; }

 private:
  ParticipantOptions options_;
  std::shared_ptr<detail::ParticipantBackend> backend_;
};

}  // namespace daisy::transport
