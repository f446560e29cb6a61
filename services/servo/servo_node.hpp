#pragma once
/// The servo's DDS side: daisy/uav/error in, daisy/uav/command out, one command per error sample, and a
/// hold for a drone whose errors stopped arriving.

#include "runtime/service.hpp"
#include "servo/servo_core.hpp"

namespace daisy::services::servo {

struct ServoNodeOptions {
  ServoGains gains;
  double hold_after_s = 0.3;  ///< a drone without errors for this long is sent a hold
};

/// Runs until a stop is requested. The drones are the scenario's vehicles that carry a target.
/// Counters: received.errors, published.commands, commands.steer, commands.hold, commands.saturated,
/// dropped.unknown_uav, latency_us.stamp_to_command_total.
int runServo(runtime::Service& service, const ServoNodeOptions& options);

}  // namespace daisy::services::servo
