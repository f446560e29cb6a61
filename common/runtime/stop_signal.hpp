#pragma once
/// A stop request that SIGINT/SIGTERM or the service itself can raise, and threads can wait on.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace daisy::runtime {

class StopSignal {
 public:
  /// Blocks SIGINT and SIGTERM for this thread and the threads it starts later; a watcher thread
  /// takes them with sigwait and requests the stop.
  StopSignal();
  ~StopSignal();
  StopSignal(const StopSignal&) = delete;
  StopSignal& operator=(const StopSignal&) = delete;

  void request();
  bool requested() const { return requested_.load(); }
  void wait();
  /// True when stopped within `timeout`.
  bool waitFor(std::chrono::nanoseconds timeout);
  /// The signal that requested the stop, 0 if none.
  int signalNumber() const { return signal_.load(); }

 private:
  std::atomic<bool> requested_{false};
  std::atomic<int> signal_{0};
  std::mutex mutex_;
  std::condition_variable cv_;
  std::thread watcher_;
};

}  // namespace daisy::runtime
