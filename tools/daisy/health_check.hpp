#pragma once
/// `daisy health SERVICE`: whether a service is working, judged from two of its own heartbeats
/// (daisy/heartbeat) some seconds apart, for container health checks and people. Working means: its
/// state is running (not starting, degraded or stopping), it took input or published output between
/// the two heartbeats (a counter named processed.*, published.* or accepted.* grew), and it did not
/// drop more than it took (the dropped.* counters grew less than those).

#include <string>

#include "transport/messages.hpp"

namespace daisy::tools {

struct HealthVerdict {
  bool healthy = false;
  /// One line for people: what was seen ("processed.poses +60 in 2.0 s") or what is wrong.
  std::string reason;
};

/// The verdict on `last`, compared with `first`, an earlier heartbeat of the same instance.
HealthVerdict judgeHealth(const msg::Heartbeat& first, const msg::Heartbeat& last);

}  // namespace daisy::tools
