#pragma once
/// Allows one log line a second per instance: a flood of bad input must not flood stderr.

#include <chrono>
#include <mutex>

namespace daisy::runtime {

class RateLimitedLog {
 public:
  /// True at most once a second.
  bool allow() {
    const auto now = std::chrono::steady_clock::now();
    std::lock_guard<std::mutex> lock(mutex_);
    if (now - last_ < std::chrono::seconds(1)) return false;
    last_ = now;
    return true;
  }

 private:
  std::mutex mutex_;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace daisy::runtime
