#pragma once
/// Counters and state of one service, published in its heartbeat (daisy/heartbeat): how much input it
/// processed and how much it dropped, by reason. Thread-safe; counting is cheap enough for every sample.

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "transport/messages.hpp"

namespace daisy::runtime {

class Health {
 public:
  /// Adds `n` to the counter `name` (created at 0). Names are dotted: "processed.frames",
  /// "dropped.malformed_image", "dropped.unknown_target", ...
  void count(const std::string& name, std::uint64_t n = 1);
  /// Shorthand for count("dropped." + reason).
  void drop(const std::string& reason, std::uint64_t n = 1) { count("dropped." + reason, n); }
  std::uint64_t value(const std::string& name) const;

  void setState(msg::ServiceState state, std::string detail = {});
  msg::ServiceState state() const;
  std::string detail() const;

  /// Extra counters computed when a heartbeat is built (e.g. a transport Reader's drop counts).
  void addSource(std::function<std::vector<msg::Counter>()> source);

  /// Every counter, sorted by name, sources included (at most 64, the IDL bound).
  std::vector<msg::Counter> snapshot() const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::uint64_t> counters_;
  std::vector<std::function<std::vector<msg::Counter>()>> sources_;
  msg::ServiceState state_ = msg::ServiceState::kStarting;
  std::string detail_;
};

}  // namespace daisy::runtime
