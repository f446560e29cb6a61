#pragma once
/// A one-slot "latest value" mailbox between a producer (a DDS callback) and one worker thread: put()
/// never blocks and replaces a value the worker has not taken yet, so the worker always gets the newest
/// one and a service that falls behind skips input instead of queueing it. Replaced values are counted.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <utility>

namespace daisy::runtime {

template <class T>
class LatestSlot {
 public:
  /// Stores `value`. True when it replaced a value not yet taken (that value is dropped).
  bool put(T value) {
    bool replaced = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      replaced = value_.has_value();
      if (replaced) ++replaced_;
      value_ = std::move(value);
    }
    cv_.notify_one();
    return replaced;
  }

  /// Waits at most `timeout` for a value and takes it; nullopt on timeout or after close().
  std::optional<T> take(std::chrono::nanoseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait_for(lock, timeout, [&] { return value_.has_value() || closed_; });
    if (closed_ || !value_) return std::nullopt;
    std::optional<T> out = std::move(value_);
    value_.reset();
    return out;
  }

  /// Wakes the worker; take() returns nullopt from now on.
  void close() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closed_ = true;
    }
    cv_.notify_all();
  }

  /// How many values were replaced before they were taken.
  std::uint64_t replaced() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return replaced_;
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<T> value_;
  std::uint64_t replaced_ = 0;
  bool closed_ = false;
};

}  // namespace daisy::runtime
