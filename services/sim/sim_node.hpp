#pragma once
/// The simulator's DDS side: plays the tick schedule on the wall clock and writes SimTruth.

#include <cstdint>
#include <string>

#include "runtime/service.hpp"

namespace daisy::sim {

/// Options of daisy-sim beyond the common ones.
struct SimOptions {
  /// Simulated seconds per wall-clock second (> 0).
  double rate = 1.0;
  /// Stamp of scenario time t = 0 (ns, CLOCK_REALTIME); unset: now + 0.5 s.
  std::int64_t epoch_ns = 0;
  bool epoch_given = false;
  /// Simulated seconds to play; negative: the scenario's last waypoint time.
  double duration_s = -1.0;
  /// "exit": end after the last tick; "wait": keep heartbeating until stopped.
  std::string on_end = "exit";
};

/// Plays `service`'s scenario: at each tick sleeps until the wall clock reaches
/// epoch + t / rate, then writes the tick's SimTruth on daisy/sim/truth. Returns the exit code.
int runSim(runtime::Service& service, const SimOptions& options);

}  // namespace daisy::sim
