#include "transport/qos.hpp"

namespace daisy::transport {

Qos qosProfile(QosProfile profile) {
  Qos qos;
  switch (profile) {
    case QosProfile::kSensorData:
      qos.reliability = Reliability::kBestEffort;
      qos.depth = 4;
      break;
    case QosProfile::kState:
      break;
    case QosProfile::kMap:
      qos.durability = Durability::kTransientLocal;
      // 10,000 targets estimated by 100 sources each: a bound, not an allocation (Fast DDS allocates as
      // instances come).
      qos.max_instances = 1'000'000;
      break;
    case QosProfile::kControl:
      qos.depth = 32;
      break;
  }
  return qos;
}

Qos defaultQos(MessageType type) {
  switch (type) {
    case MessageType::kImage: return qosProfile(QosProfile::kSensorData);
    case MessageType::kCameraInfo:
    case MessageType::kTargetEstimate: return qosProfile(QosProfile::kMap);
    case MessageType::kFrameFeatures:
    case MessageType::kHomographyEstimate:
    case MessageType::kUavHomography: {
      Qos qos = qosProfile(QosProfile::kState);
      qos.depth = 16;
      return qos;
    }
    case MessageType::kOdometry: {
      // Every sample counts (a lost one makes the fusion take a longer interval at once, which it
      // bounds conservatively); at 100 Hz, 32 is a third of a second.
      Qos qos = qosProfile(QosProfile::kState);
      qos.depth = 32;
      return qos;
    }
    case MessageType::kUavError:
    case MessageType::kVelocityCommand: return qosProfile(QosProfile::kControl);
    case MessageType::kVehiclePose:
    case MessageType::kSimTruth:
    case MessageType::kHeartbeat: return qosProfile(QosProfile::kState);
  }
  return Qos{};
}

namespace topics {
std::string image(const std::string& camera_name) {
  // Cyclone DDS 0.10 takes topic names of [A-Za-z0-9_/] only ("wmr1-fwd" fails dds_create_topic).
  std::string name = camera_name;
  for (char& c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    if (!ok) c = '_';
  }
  return "daisy/camera/" + name + "/image";
}
}  // namespace topics

}  // namespace daisy::transport
