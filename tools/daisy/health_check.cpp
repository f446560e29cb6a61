#include "health_check.hpp"

#include <cstdio>
#include <map>

namespace daisy::tools {
namespace {

bool startsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

/// Whether a counter counts input taken or output made.
bool countsWork(const std::string& name) {
  return startsWith(name, "processed.") || startsWith(name, "published.") || startsWith(name, "accepted.");
}

}  // namespace

HealthVerdict judgeHealth(const msg::Heartbeat& first, const msg::Heartbeat& last) {
  const std::string& name = last.service_name;
  switch (last.state) {
    case msg::ServiceState::kStarting:
      return {false, name + ": starting"};
    case msg::ServiceState::kStopping:
      return {false, name + ": stopping"};
    case msg::ServiceState::kDegraded:
      return {false, name + ": degraded" + (last.detail.empty() ? "" : ": " + last.detail)};
    case msg::ServiceState::kRunning:
      break;
  }
  std::map<std::string, std::uint64_t> before;
  for (const msg::Counter& c : first.counters) before[c.name] = c.value;
  std::uint64_t work = 0, dropped = 0;
  std::string busiest, worst_drop;
  std::uint64_t busiest_delta = 0, worst_drop_delta = 0;
  for (const msg::Counter& c : last.counters) {
    const auto it = before.find(c.name);
    const std::uint64_t was = it == before.end() ? 0 : it->second;
    const std::uint64_t delta = c.value > was ? c.value - was : 0;
    if (countsWork(c.name)) {
      work += delta;
      if (delta > busiest_delta) busiest_delta = delta, busiest = c.name;
    } else if (startsWith(c.name, "dropped.")) {
      dropped += delta;
      if (delta > worst_drop_delta) worst_drop_delta = delta, worst_drop = c.name;
    }
  }
  char seconds[32];
  std::snprintf(seconds, sizeof seconds, "%.1f s", static_cast<double>(last.stamp_ns - first.stamp_ns) * 1e-9);
  if (work == 0) return {false, name + ": took no input and published nothing in " + seconds};
  if (dropped > work)
    return {false, name + ": dropped more than it took in " + seconds + " (" + worst_drop + " +" +
                       std::to_string(worst_drop_delta) + ")"};
  return {true, name + ": working (" + busiest + " +" + std::to_string(busiest_delta) + " in " + seconds + ")"};
}

}  // namespace daisy::tools
