#pragma once
/// Named QoS profiles (DESIGN.md, topic table) and the topic names daisy uses.

#include <cstdint>
#include <string>

#include "transport/message_traits.hpp"

namespace daisy::transport {

enum class Reliability : std::uint8_t { kBestEffort, kReliable };
enum class Durability : std::uint8_t { kVolatile, kTransientLocal };
enum class History : std::uint8_t { kKeepLast, kKeepAll };

/// The QoS of one writer or reader; both vendors get the same values.
struct Qos {
  Reliability reliability = Reliability::kReliable;
  Durability durability = Durability::kVolatile;
  History history = History::kKeepLast;
  std::int32_t depth = 1;  ///< samples kept per instance with kKeepLast
  /// Writers: how long write() may block on a full reliable history before it fails (ms).
  std::int32_t max_blocking_ms = 100;
  /// Instances a writer or reader holds at most (Fast DDS; Cyclone's are unlimited). A fleet map holds one
  /// instance per target and source.
  std::int32_t max_instances = 1000;
};

enum class QosProfile : std::uint8_t {
  kSensorData,  ///< images: best effort, volatile, keep last 4 (a late frame is worth less than a new one)
  kState,       ///< per-frame results and latest state: reliable, volatile, keep last 1 by default
  kMap,         ///< camera info, map targets: reliable, transient local, keep last 1 per instance, 10^6 instances
  kControl,     ///< regulation errors, commands: reliable, volatile, keep last 32
};

/// The QoS of a profile.
Qos qosProfile(QosProfile profile);

/// The QoS DESIGN.md gives each topic type (features and homography: state with depth 16; odometry 32).
Qos defaultQos(MessageType type);
template <class T>
Qos defaultQos() {
  return defaultQos(MessageTraits<T>::kType);
}

/// Topic names of DESIGN.md's table.
namespace topics {
/// daisy/camera/<camera_name>/image, every character of the name outside [A-Za-z0-9_] replaced by '_'
/// (Cyclone DDS 0.10 refuses topic names with '-', '.', ...): "wmr1-fwd" -> daisy/camera/wmr1_fwd/image.
std::string image(const std::string& camera_name);
inline constexpr const char* kCameraInfo = "daisy/camera/info";
inline constexpr const char* kFeatures = "daisy/features";
inline constexpr const char* kHomography = "daisy/homography";
inline constexpr const char* kVehiclePose = "daisy/vehicle/pose";
inline constexpr const char* kVehicleOdometry = "daisy/vehicle/odometry";
inline constexpr const char* kMapTargets = "daisy/map/targets";
inline constexpr const char* kUavHomography = "daisy/uav/homography";
inline constexpr const char* kUavError = "daisy/uav/error";
inline constexpr const char* kUavCommand = "daisy/uav/command";
inline constexpr const char* kSimTruth = "daisy/sim/truth";
inline constexpr const char* kHeartbeat = "daisy/heartbeat";
}  // namespace topics

}  // namespace daisy::transport
