#pragma once
/// The one rule for a stream's stamps at a service's input: a stamp newer than the last is taken; a
/// duplicate or slightly older one is stale; one more than `restart_ns` older than the last is a
/// restarted source (a simulator or camera started again, its clock begun anew), whose new clock is
/// followed from there.

#include <cstdint>

namespace daisy::runtime {

enum class StampOrder { kNewer, kStale, kRestarted };

inline const char* toString(StampOrder order) {
  switch (order) {
    case StampOrder::kNewer:
      return "newer";
    case StampOrder::kStale:
      return "stale";
    case StampOrder::kRestarted:
      return "restarted";
  }
  return "stale";
}

/// The last stamp of one stream.
class StreamClock {
 public:
  explicit StreamClock(std::int64_t restart_ns = 1'000'000'000) : restart_ns_(restart_ns) {}

  /// Where `stamp_ns` stands; the stream's last stamp becomes `stamp_ns` unless it is stale.
  StampOrder admit(std::int64_t stamp_ns) {
    if (seen_ && stamp_ns <= last_ns_) {
      if (last_ns_ - stamp_ns < restart_ns_) return StampOrder::kStale;
      last_ns_ = stamp_ns;
      return StampOrder::kRestarted;
    }
    seen_ = true;
    last_ns_ = stamp_ns;
    return StampOrder::kNewer;
  }

  /// The last stamp taken (0 before the first).
  std::int64_t last() const { return last_ns_; }

 private:
  std::int64_t restart_ns_;
  std::int64_t last_ns_ = 0;
  bool seen_ = false;
};

}  // namespace daisy::runtime
