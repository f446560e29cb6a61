#pragma once
// What the in-process stage benchmarks share: a steady clock in milliseconds, p50/p99/mean of a sample as
// JSON, and one line on stderr for a bad start.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace daisy::bench {

using Clock = std::chrono::steady_clock;
inline double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

inline nlohmann::json stats(std::vector<double> v) {
  if (v.empty()) return nullptr;
  std::sort(v.begin(), v.end());
  auto q = [&](double p) { return v[std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5))]; };
  double sum = 0;
  for (double x : v) sum += x;
  return {{"p50", q(0.5)}, {"p99", q(0.99)}, {"mean", sum / v.size()}, {"n", v.size()}};
}

/// Prints "<program>: <message>" on stderr; returns the exit code 2.
inline int fail(const char* program, const std::string& message) {
  std::fprintf(stderr, "%s: %s\n", program, message.c_str());
  return 2;
}

}  // namespace daisy::bench
