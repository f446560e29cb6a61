#pragma once
/// Every daisy message as one JSON object (for `daisy echo`): field names as in idl/daisy.idl, enums
/// as their lower-case names, ids as unsigned integers. Images give their metadata and
/// "pixel_bytes", never the pixels.

#include <nlohmann/json.hpp>

#include "transport/messages.hpp"

namespace daisy::tools {

nlohmann::json toJson(const msg::Pose& m);
nlohmann::json toJson(const msg::Image& m);
nlohmann::json toJson(const msg::CameraInfo& m);
nlohmann::json toJson(const msg::FrameFeatures& m);
nlohmann::json toJson(const msg::HomographyEstimate& m);
nlohmann::json toJson(const msg::VehiclePose& m);
nlohmann::json toJson(const msg::Odometry& m);
nlohmann::json toJson(const msg::TargetEstimate& m);
nlohmann::json toJson(const msg::UavHomography& m);
nlohmann::json toJson(const msg::UavError& m);
nlohmann::json toJson(const msg::VelocityCommand& m);
nlohmann::json toJson(const msg::SimTruth& m);
nlohmann::json toJson(const msg::Heartbeat& m);

const char* serviceStateName(msg::ServiceState state);
const char* entityKindName(msg::EntityKind kind);

}  // namespace daisy::tools
