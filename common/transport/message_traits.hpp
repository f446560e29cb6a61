#pragma once
/// Compile-time facts about each message struct: its DDS type name, its key fields.

#include <array>
#include <cstddef>
#include <cstdint>

#include "transport/messages.hpp"

namespace daisy::transport {

/// Every topic type daisy sends; the backends dispatch on it.
enum class MessageType : std::uint8_t {
  kImage,
  kCameraInfo,
  kFrameFeatures,
  kHomographyEstimate,
  kVehiclePose,
  kOdometry,
  kTargetEstimate,
  kUavHomography,
  kUavError,
  kVelocityCommand,
  kSimTruth,
  kHeartbeat,
};
inline constexpr std::size_t kMessageTypeCount = 12;

/// Key fields of a sample in IDL order (unused slots are zero). Every keyed daisy type has two
/// uint64 keys (see idl/daisy.idl for why).
using KeyValue = std::array<std::uint64_t, 2>;

template <class T>
struct MessageTraits;

#define DAISY_TRAITS_0(T)                                          \
  template <>                                                      \
  struct MessageTraits<msg::T> {                                   \
    static constexpr MessageType kType = MessageType::k##T;        \
    static constexpr const char* kTypeName = "daisy::" #T;         \
    static constexpr std::size_t kKeyCount = 0;                    \
    static KeyValue key(const msg::T&) { return {0, 0}; }          \
    static void setKey(msg::T&, const KeyValue&) {}                \
  };
#define DAISY_TRAITS_2(T, k0, k1)                                                            \
  template <>                                                                                \
  struct MessageTraits<msg::T> {                                                             \
    static constexpr MessageType kType = MessageType::k##T;                                  \
    static constexpr const char* kTypeName = "daisy::" #T;                                   \
    static constexpr std::size_t kKeyCount = 2;                                              \
    static KeyValue key(const msg::T& m) { return {m.k0, m.k1}; }                            \
    static void setKey(msg::T& m, const KeyValue& key) { m.k0 = key[0]; m.k1 = key[1]; }     \
  };

DAISY_TRAITS_0(Image)
DAISY_TRAITS_2(CameraInfo, camera_id, vehicle_id)
DAISY_TRAITS_2(FrameFeatures, camera_id, vehicle_id)
DAISY_TRAITS_2(HomographyEstimate, camera_id, target_id)
DAISY_TRAITS_2(VehiclePose, vehicle_id, source_id)
DAISY_TRAITS_2(Odometry, vehicle_id, source_id)
DAISY_TRAITS_2(TargetEstimate, target_id, source_id)
DAISY_TRAITS_2(UavHomography, uav_id, camera_id)
DAISY_TRAITS_2(UavError, uav_id, source_id)
DAISY_TRAITS_2(VelocityCommand, uav_id, source_id)
DAISY_TRAITS_2(SimTruth, entity_id, source_id)
DAISY_TRAITS_2(Heartbeat, service_id, instance_id)

#undef DAISY_TRAITS_0
#undef DAISY_TRAITS_2

/// The DDS type name of a message type ("daisy::Image", ...).
const char* typeName(MessageType type);

/// Tag naming a message struct T, passed to the visitors of `visitMessageType`.
template <class T>
struct MessageTag {
  using Type = T;
};

/// The one place that maps a MessageType to its struct: returns f(MessageTag<T>{}) for the struct T
/// of `type`, or unknown() for a value outside the enum.
template <class F, class Unknown>
decltype(auto) visitMessageType(MessageType type, F&& f, Unknown&& unknown) {
  switch (type) {
    case MessageType::kImage: return f(MessageTag<msg::Image>{});
    case MessageType::kCameraInfo: return f(MessageTag<msg::CameraInfo>{});
    case MessageType::kFrameFeatures: return f(MessageTag<msg::FrameFeatures>{});
    case MessageType::kHomographyEstimate: return f(MessageTag<msg::HomographyEstimate>{});
    case MessageType::kVehiclePose: return f(MessageTag<msg::VehiclePose>{});
    case MessageType::kOdometry: return f(MessageTag<msg::Odometry>{});
    case MessageType::kTargetEstimate: return f(MessageTag<msg::TargetEstimate>{});
    case MessageType::kUavHomography: return f(MessageTag<msg::UavHomography>{});
    case MessageType::kUavError: return f(MessageTag<msg::UavError>{});
    case MessageType::kVelocityCommand: return f(MessageTag<msg::VelocityCommand>{});
    case MessageType::kSimTruth: return f(MessageTag<msg::SimTruth>{});
    case MessageType::kHeartbeat: return f(MessageTag<msg::Heartbeat>{});
  }
  return unknown();
}

}  // namespace daisy::transport
