#include "message_json.hpp"

#include "report.hpp"

namespace daisy::tools {

using nlohmann::json;

const char* serviceStateName(msg::ServiceState state) {
  switch (state) {
    case msg::ServiceState::kStarting: return "starting";
    case msg::ServiceState::kRunning: return "running";
    case msg::ServiceState::kDegraded: return "degraded";
    case msg::ServiceState::kStopping: return "stopping";
  }
  return "unknown";
}

const char* entityKindName(msg::EntityKind kind) {
  switch (kind) {
    case msg::EntityKind::kVehicle: return "vehicle";
    case msg::EntityKind::kCamera: return "camera";
    case msg::EntityKind::kTarget: return "target";
    case msg::EntityKind::kUav: return "uav";
  }
  return "unknown";
}

json toJson(const msg::Pose& m) { return {{"position_m", m.position_m}, {"quaternion_wxyz", m.quaternion_wxyz}}; }

json toJson(const msg::Image& m) {
  return {{"camera_id", m.camera_id}, {"vehicle_id", m.vehicle_id}, {"stamp_ns", m.stamp_ns},
          {"sequence_number", m.sequence_number}, {"width_px", m.width_px}, {"height_px", m.height_px},
          {"step_bytes", m.step_bytes}, {"encoding", m.encoding}, {"pixel_bytes", m.pixels.size()}};
}

json toJson(const msg::CameraInfo& m) {
  return {{"camera_id", m.camera_id}, {"vehicle_id", m.vehicle_id}, {"camera_name", m.camera_name},
          {"stamp_ns", m.stamp_ns}, {"width_px", m.width_px}, {"height_px", m.height_px},
          {"fx_px", m.fx_px}, {"fy_px", m.fy_px}, {"cx_px", m.cx_px}, {"cy_px", m.cy_px},
          {"skew_px", m.skew_px}, {"distortion", m.distortion}, {"T_V_C", toJson(m.T_V_C)}};
}

namespace {
const char* uavStatusName(msg::UavStatus status) {
  switch (status) {
    case msg::UavStatus::kTracked: return "tracked";
    case msg::UavStatus::kLost: return "lost";
    case msg::UavStatus::kAmbiguous: return "ambiguous";
  }
  return "unknown";
}
json observationJson(const msg::TargetObservation& t) {
  return {{"target_id", t.target_id}, {"family", t.family}, {"code", t.code}, {"corners_px", t.corners_px},
          {"corner_covariance_px2", t.corner_covariance_px2}};
}
json candidateJson(const msg::DecompositionCandidate& c) {
  return {{"R", c.R}, {"x_h", c.x_h}, {"n", c.n}, {"reprojection_error_px", c.reprojection_error_px},
          {"visible", c.visible}};
}
json planeJson(const msg::UavPlaneHomography& h) {
  json candidates = json::array();
  for (const auto& c : h.candidates) candidates.push_back(candidateJson(c));
  return {{"G", h.G}, {"H", h.H}, {"alpha", h.alpha}, {"known_normal", candidateJson(h.known_normal)},
          {"candidates", candidates}, {"chosen_index", h.chosen_index}, {"margin", h.margin}};
}
}  // namespace

json toJson(const msg::FrameFeatures& m) {
  json targets = json::array();
  for (const msg::TargetObservation& t : m.targets) targets.push_back(observationJson(t));
  return {{"camera_id", m.camera_id}, {"vehicle_id", m.vehicle_id}, {"stamp_ns", m.stamp_ns},
          {"sequence_number", m.sequence_number}, {"targets", targets}};
}

json toJson(const msg::HomographyEstimate& m) {
  json candidates = json::array();
  for (const msg::DecompositionCandidate& c : m.candidates) candidates.push_back(candidateJson(c));
  return {{"camera_id", m.camera_id}, {"target_id", m.target_id}, {"vehicle_id", m.vehicle_id},
          {"reference_camera_id", m.reference_camera_id}, {"stamp_ns", m.stamp_ns},
          {"sequence_number", m.sequence_number}, {"G", m.G}, {"H", m.H}, {"G_plane", m.G_plane},
          {"alpha", m.alpha}, {"reference_distance_m", m.reference_distance_m}, {"candidates", candidates},
          {"chosen_index", m.chosen_index}, {"margin", m.margin}, {"choice_reason", m.choice_reason}};
}

json toJson(const msg::VehiclePose& m) {
  json sources = json::array();
  for (const msg::PoseSource& s : m.sources)
    sources.push_back({{"target_id", s.target_id}, {"camera_id", s.camera_id}, {"paper_case", s.paper_case}});
  return {{"vehicle_id", m.vehicle_id}, {"source_id", m.source_id}, {"stamp_ns", m.stamp_ns},
          {"T_G_V", toJson(m.T_G_V)}, {"covariance", m.covariance}, {"sources", sources},
          {"status", m.status == msg::PoseStatus::kCoasted ? "coasted" : "measured"}, {"coasted_s", m.coasted_s}};
}

json toJson(const msg::Odometry& m) {
  return {{"vehicle_id", m.vehicle_id}, {"source_id", m.source_id}, {"stamp_ns", m.stamp_ns},
          {"T_O_V", toJson(m.T_O_V)}, {"linear_mps", m.linear_mps}, {"angular_radps", m.angular_radps},
          {"covariance", m.covariance}};
}

json toJson(const msg::TargetEstimate& m) {
  return {{"target_id", m.target_id}, {"source_id", m.source_id}, {"target_name", m.target_name},
          {"family", m.family}, {"code", m.code}, {"size_m", m.size_m}, {"stamp_ns", m.stamp_ns},
          {"T_G_T", toJson(m.T_G_T)}, {"covariance", m.covariance}, {"status", targetStatusName(m.status)},
          {"observation_count", m.observation_count}, {"revision", m.revision}};
}

json toJson(const msg::UavHomography& m) {
  return {{"uav_id", m.uav_id}, {"camera_id", m.camera_id}, {"vehicle_id", m.vehicle_id}, {"stamp_ns", m.stamp_ns},
          {"sequence_number", m.sequence_number}, {"status", uavStatusName(m.status)}, {"detail", m.detail},
          {"drone", observationJson(m.drone)}, {"reference", observationJson(m.reference)},
          {"desired", observationJson(m.desired)}, {"reference_apriori", observationJson(m.reference_apriori)},
          {"R_star_r", m.R_star_r}, {"reference_depth_m", m.reference_depth_m}, {"G", planeJson(m.G)},
          {"G_rd", planeJson(m.G_rd)}, {"G_r", planeJson(m.G_r)}};
}

json toJson(const msg::UavError& m) {
  return {{"uav_id", m.uav_id}, {"source_id", m.source_id}, {"stamp_ns", m.stamp_ns},
          {"status", uavStatusName(m.status)}, {"e_v", m.e_v}, {"e_omega", m.e_omega},
          {"covariance", m.covariance}, {"R_prime", m.R_prime}, {"R_rd", m.R_rd}, {"m_e", m.m_e},
          {"reference_depth_m", m.reference_depth_m}, {"depth_ratios", m.depth_ratios}, {"detail", m.detail}};
}

json toJson(const msg::VelocityCommand& m) {
  return {{"uav_id", m.uav_id}, {"source_id", m.source_id}, {"stamp_ns", m.stamp_ns},
          {"mode", m.mode == msg::CommandMode::kSteer ? "steer" : "hold"}, {"linear_mps", m.linear_mps},
          {"angular_radps", m.angular_radps}, {"saturated", m.saturated}, {"reason", m.reason}};
}

json toJson(const msg::SimTruth& m) {
  return {{"entity_id", m.entity_id}, {"source_id", m.source_id}, {"kind", entityKindName(m.kind)},
          {"name", m.name}, {"stamp_ns", m.stamp_ns}, {"T_G_E", toJson(m.T_G_E)},
          {"linear_velocity_mps", m.linear_velocity_mps}, {"angular_velocity_radps", m.angular_velocity_radps}};
}

json toJson(const msg::Heartbeat& m) {
  json counters = json::object();
  for (const msg::Counter& c : m.counters) counters[c.name] = c.value;
  return {{"service_id", m.service_id}, {"instance_id", m.instance_id}, {"service_name", m.service_name},
          {"host", m.host}, {"pid", m.pid}, {"stamp_ns", m.stamp_ns}, {"sequence_number", m.sequence_number},
          {"state", serviceStateName(m.state)}, {"detail", m.detail}, {"counters", counters}};
}

}  // namespace daisy::tools
