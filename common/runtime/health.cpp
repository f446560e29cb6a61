#include "runtime/health.hpp"

#include <algorithm>

namespace daisy::runtime {

void Health::count(const std::string& name, std::uint64_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  counters_[name] += n;
}

std::uint64_t Health::value(const std::string& name) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = counters_.find(name);
  return it == counters_.end() ? 0 : it->second;
}

void Health::setState(msg::ServiceState state, std::string detail) {
  std::lock_guard<std::mutex> lock(mutex_);
  state_ = state;
  detail_ = std::move(detail);
}

msg::ServiceState Health::state() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return state_;
}

std::string Health::detail() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return detail_;
}

void Health::addSource(std::function<std::vector<msg::Counter>()> source) {
  std::lock_guard<std::mutex> lock(mutex_);
  sources_.push_back(std::move(source));
}

std::vector<msg::Counter> Health::snapshot() const {
  std::map<std::string, std::uint64_t> all;
  std::vector<std::function<std::vector<msg::Counter>()>> sources;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    all = counters_;
    sources = sources_;
  }
  for (const auto& source : sources) {
    for (auto& c : source()) all[c.name] += c.value;
  }
  std::vector<msg::Counter> out;
  for (auto& [name, value] : all) {
    if (out.size() == 64) break;
    out.push_back({name, value});
  }
  return out;
}

}  // namespace daisy::runtime
