#include "transport/fastdds/fastdds_convert.hpp"

#include <utility>

#include "transport/image_cdr.hpp"

namespace daisy::transport::fastdds {
namespace {

void toFastPose(const msg::Pose& in, ::daisy::Pose& out) {
  out.position_m(in.position_m);
  out.quaternion_wxyz(in.quaternion_wxyz);
}

void fromFastPose(const ::daisy::Pose& in, msg::Pose& out) {
  out.position_m = in.position_m();
  out.quaternion_wxyz = in.quaternion_wxyz();
}

void toFastHeader(const msg::Image& in, ::daisy::Image& out) {
  out.camera_id(in.camera_id);
  out.vehicle_id(in.vehicle_id);
  out.stamp_ns(in.stamp_ns);
  out.sequence_number(in.sequence_number);
  out.width_px(in.width_px);
  out.height_px(in.height_px);
  out.step_bytes(in.step_bytes);
  out.encoding(in.encoding);
}

void toFastObservation(const msg::TargetObservation& t, ::daisy::TargetObservation& out) {
  out.target_id(t.target_id);
  out.family(t.family);
  out.code(t.code);
  out.corners_px(t.corners_px);
  out.corner_covariance_px2(t.corner_covariance_px2);
}
void fromFastObservation(::daisy::TargetObservation& t, msg::TargetObservation& out) {
  out.target_id = t.target_id();
  out.family = std::move(t.family());
  out.code = t.code();
  out.corners_px = t.corners_px();
  out.corner_covariance_px2 = t.corner_covariance_px2();
}
void toFastCandidate(const msg::DecompositionCandidate& c, ::daisy::DecompositionCandidate& out) {
  out.R(c.R);
  out.x_h(c.x_h);
  out.n(c.n);
  out.reprojection_error_px(c.reprojection_error_px);
  out.visible(c.visible);
}
void fromFastCandidate(const ::daisy::DecompositionCandidate& c, msg::DecompositionCandidate& out) {
  out.R = c.R();
  out.x_h = c.x_h();
  out.n = c.n();
  out.reprojection_error_px = c.reprojection_error_px();
  out.visible = c.visible();
}
void toFastPlane(const msg::UavPlaneHomography& in, ::daisy::UavPlaneHomography& out) {
  out.G(in.G);
  out.H(in.H);
  out.alpha(in.alpha);
  toFastCandidate(in.known_normal, out.known_normal());
  out.candidates().resize(in.candidates.size());
  for (std::size_t i = 0; i < in.candidates.size(); ++i) toFastCandidate(in.candidates[i], out.candidates()[i]);
  out.chosen_index(in.chosen_index);
  out.margin(in.margin);
}
void fromFastPlane(const ::daisy::UavPlaneHomography& in, msg::UavPlaneHomography& out) {
  out.G = in.G();
  out.H = in.H();
  out.alpha = in.alpha();
  fromFastCandidate(in.known_normal(), out.known_normal);
  out.candidates.resize(in.candidates().size());
  for (std::size_t i = 0; i < out.candidates.size(); ++i) fromFastCandidate(in.candidates()[i], out.candidates[i]);
  out.chosen_index = in.chosen_index();
  out.margin = in.margin();
}

}  // namespace

void toFast(const msg::Image& in, ::daisy::Image& out) {
  toFastHeader(in, out);
  out.pixels(in.pixels);
}

void toFast(msg::Image&& in, ::daisy::Image& out) {
  toFastHeader(in, out);
  out.pixels(std::move(in.pixels));
}

bool ImageTopicType::deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) {
  try {  // never throws, as GuardedTopicType
    msg::Image image;
    if (!imageFromCdr(payload->data, payload->length, image, pool_.get())) {
      return ::daisy::ImagePubSubType::deserialize(payload, data);
    }
    toFast(std::move(image), *static_cast<::daisy::Image*>(data));
    return true;
  } catch (...) {
    return false;
  }
}

void fromFast(::daisy::Image& in, msg::Image& out) {
  out.camera_id = in.camera_id();
  out.vehicle_id = in.vehicle_id();
  out.stamp_ns = in.stamp_ns();
  out.sequence_number = in.sequence_number();
  out.width_px = in.width_px();
  out.height_px = in.height_px();
  out.step_bytes = in.step_bytes();
  out.encoding = std::move(in.encoding());
  out.pixels = std::move(in.pixels());
}

void toFast(const msg::CameraInfo& in, ::daisy::CameraInfo& out) {
  out.camera_id(in.camera_id);
  out.vehicle_id(in.vehicle_id);
  out.camera_name(in.camera_name);
  out.stamp_ns(in.stamp_ns);
  out.width_px(in.width_px);
  out.height_px(in.height_px);
  out.fx_px(in.fx_px);
  out.fy_px(in.fy_px);
  out.cx_px(in.cx_px);
  out.cy_px(in.cy_px);
  out.skew_px(in.skew_px);
  out.distortion(in.distortion);
  toFastPose(in.T_V_C, out.T_V_C());
}

void fromFast(::daisy::CameraInfo& in, msg::CameraInfo& out) {
  out.camera_id = in.camera_id();
  out.vehicle_id = in.vehicle_id();
  out.camera_name = std::move(in.camera_name());
  out.stamp_ns = in.stamp_ns();
  out.width_px = in.width_px();
  out.height_px = in.height_px();
  out.fx_px = in.fx_px();
  out.fy_px = in.fy_px();
  out.cx_px = in.cx_px();
  out.cy_px = in.cy_px();
  out.skew_px = in.skew_px();
  out.distortion = std::move(in.distortion());
  fromFastPose(in.T_V_C(), out.T_V_C);
}

void toFast(const msg::FrameFeatures& in, ::daisy::FrameFeatures& out) {
  out.camera_id(in.camera_id);
  out.vehicle_id(in.vehicle_id);
  out.stamp_ns(in.stamp_ns);
  out.sequence_number(in.sequence_number);
  auto& targets = out.targets();
  targets.resize(in.targets.size());
  for (std::size_t i = 0; i < in.targets.size(); ++i) {
    toFastObservation(in.targets[i], targets[i]);
  }
}

void fromFast(::daisy::FrameFeatures& in, msg::FrameFeatures& out) {
  out.camera_id = in.camera_id();
  out.vehicle_id = in.vehicle_id();
  out.stamp_ns = in.stamp_ns();
  out.sequence_number = in.sequence_number();
  out.targets.resize(in.targets().size());
  for (std::size_t i = 0; i < out.targets.size(); ++i) {
    fromFastObservation(in.targets()[i], out.targets[i]);
  }
}

void toFast(const msg::HomographyEstimate& in, ::daisy::HomographyEstimate& out) {
  out.camera_id(in.camera_id);
  out.vehicle_id(in.vehicle_id);
  out.target_id(in.target_id);
  out.reference_camera_id(in.reference_camera_id);
  out.stamp_ns(in.stamp_ns);
  out.sequence_number(in.sequence_number);
  out.G(in.G);
  out.H(in.H);
  out.G_plane(in.G_plane);
  out.alpha(in.alpha);
  out.reference_distance_m(in.reference_distance_m);
  auto& candidates = out.candidates();
  candidates.resize(in.candidates.size());
  for (std::size_t i = 0; i < in.candidates.size(); ++i) {
    toFastCandidate(in.candidates[i], candidates[i]);
  }
  out.chosen_index(in.chosen_index);
  out.margin(in.margin);
  out.choice_reason(in.choice_reason);
}

void fromFast(::daisy::HomographyEstimate& in, msg::HomographyEstimate& out) {
  out.camera_id = in.camera_id();
  out.vehicle_id = in.vehicle_id();
  out.target_id = in.target_id();
  out.reference_camera_id = in.reference_camera_id();
  out.stamp_ns = in.stamp_ns();
  out.sequence_number = in.sequence_number();
  out.G = in.G();
  out.H = in.H();
  out.G_plane = in.G_plane();
  out.alpha = in.alpha();
  out.reference_distance_m = in.reference_distance_m();
  out.candidates.resize(in.candidates().size());
  for (std::size_t i = 0; i < out.candidates.size(); ++i) {
    fromFastCandidate(in.candidates()[i], out.candidates[i]);
  }
  out.chosen_index = in.chosen_index();
  out.margin = in.margin();
  out.choice_reason = std::move(in.choice_reason());
}

void toFast(const msg::VehiclePose& in, ::daisy::VehiclePose& out) {
  out.vehicle_id(in.vehicle_id);
  out.source_id(in.source_id);
  out.stamp_ns(in.stamp_ns);
  toFastPose(in.T_G_V, out.T_G_V());
  out.covariance(in.covariance);
  auto& sources = out.sources();
  sources.resize(in.sources.size());
  for (std::size_t i = 0; i < in.sources.size(); ++i) {
    sources[i].target_id(in.sources[i].target_id);
    sources[i].camera_id(in.sources[i].camera_id);
    sources[i].paper_case(in.sources[i].paper_case);
  }
  out.status(static_cast<::daisy::PoseStatus>(in.status));
  out.coasted_s(in.coasted_s);
}

void fromFast(::daisy::VehiclePose& in, msg::VehiclePose& out) {
  out.vehicle_id = in.vehicle_id();
  out.source_id = in.source_id();
  out.stamp_ns = in.stamp_ns();
  fromFastPose(in.T_G_V(), out.T_G_V);
  out.covariance = in.covariance();
  out.sources.resize(in.sources().size());
  for (std::size_t i = 0; i < out.sources.size(); ++i) {
    out.sources[i].target_id = in.sources()[i].target_id();
    out.sources[i].camera_id = in.sources()[i].camera_id();
    out.sources[i].paper_case = in.sources()[i].paper_case();
  }
  out.status = static_cast<msg::PoseStatus>(in.status());
  out.coasted_s = in.coasted_s();
}

void toFast(const msg::Odometry& in, ::daisy::Odometry& out) {
  out.vehicle_id(in.vehicle_id);
  out.source_id(in.source_id);
  out.stamp_ns(in.stamp_ns);
  toFastPose(in.T_O_V, out.T_O_V());
  out.linear_mps(in.linear_mps);
  out.angular_radps(in.angular_radps);
  out.covariance(in.covariance);
}

void fromFast(::daisy::Odometry& in, msg::Odometry& out) {
  out.vehicle_id = in.vehicle_id();
  out.source_id = in.source_id();
  out.stamp_ns = in.stamp_ns();
  fromFastPose(in.T_O_V(), out.T_O_V);
  out.linear_mps = in.linear_mps();
  out.angular_radps = in.angular_radps();
  out.covariance = in.covariance();
}

void toFast(const msg::TargetEstimate& in, ::daisy::TargetEstimate& out) {
  out.target_id(in.target_id);
  out.source_id(in.source_id);
  out.target_name(in.target_name);
  out.family(in.family);
  out.code(in.code);
  out.size_m(in.size_m);
  out.stamp_ns(in.stamp_ns);
  toFastPose(in.T_G_T, out.T_G_T());
  out.covariance(in.covariance);
  out.status(static_cast<::daisy::TargetStatus>(in.status));
  out.observation_count(in.observation_count);
  out.revision(in.revision);
}

void fromFast(::daisy::TargetEstimate& in, msg::TargetEstimate& out) {
  out.target_id = in.target_id();
  out.source_id = in.source_id();
  out.target_name = std::move(in.target_name());
  out.family = std::move(in.family());
  out.code = in.code();
  out.size_m = in.size_m();
  out.stamp_ns = in.stamp_ns();
  fromFastPose(in.T_G_T(), out.T_G_T);
  out.covariance = in.covariance();
  out.status = static_cast<msg::TargetStatus>(in.status());
  out.observation_count = in.observation_count();
  out.revision = in.revision();
}

void toFast(const msg::UavHomography& in, ::daisy::UavHomography& out) {
  out.uav_id(in.uav_id);
  out.camera_id(in.camera_id);
  out.vehicle_id(in.vehicle_id);
  out.stamp_ns(in.stamp_ns);
  out.sequence_number(in.sequence_number);
  out.status(static_cast<::daisy::UavStatus>(in.status));
  out.detail(in.detail);
  toFastObservation(in.drone, out.drone());
  toFastObservation(in.reference, out.reference());
  toFastObservation(in.desired, out.desired());
  toFastObservation(in.reference_apriori, out.reference_apriori());
  out.R_star_r(in.R_star_r);
  out.reference_depth_m(in.reference_depth_m);
  toFastPlane(in.G, out.G());
  toFastPlane(in.G_rd, out.G_rd());
  toFastPlane(in.G_r, out.G_r());
}

void fromFast(::daisy::UavHomography& in, msg::UavHomography& out) {
  out.uav_id = in.uav_id();
  out.camera_id = in.camera_id();
  out.vehicle_id = in.vehicle_id();
  out.stamp_ns = in.stamp_ns();
  out.sequence_number = in.sequence_number();
  out.status = static_cast<msg::UavStatus>(in.status());
  out.detail = std::move(in.detail());
  fromFastObservation(in.drone(), out.drone);
  fromFastObservation(in.reference(), out.reference);
  fromFastObservation(in.desired(), out.desired);
  fromFastObservation(in.reference_apriori(), out.reference_apriori);
  out.R_star_r = in.R_star_r();
  out.reference_depth_m = in.reference_depth_m();
  fromFastPlane(in.G(), out.G);
  fromFastPlane(in.G_rd(), out.G_rd);
  fromFastPlane(in.G_r(), out.G_r);
}

void toFast(const msg::UavError& in, ::daisy::UavError& out) {
  out.uav_id(in.uav_id);
  out.source_id(in.source_id);
  out.stamp_ns(in.stamp_ns);
  out.status(static_cast<::daisy::UavStatus>(in.status));
  out.e_v(in.e_v);
  out.e_omega(in.e_omega);
  out.covariance(in.covariance);
  out.R_prime(in.R_prime);
  out.R_rd(in.R_rd);
  out.m_e(in.m_e);
  out.reference_depth_m(in.reference_depth_m);
  out.depth_ratios(in.depth_ratios);
  out.detail(in.detail);
}

void toFast(const msg::VelocityCommand& in, ::daisy::VelocityCommand& out) {
  out.uav_id(in.uav_id);
  out.source_id(in.source_id);
  out.stamp_ns(in.stamp_ns);
  out.mode(static_cast<::daisy::CommandMode>(in.mode));
  out.linear_mps(in.linear_mps);
  out.angular_radps(in.angular_radps);
  out.saturated(in.saturated);
  out.reason(in.reason);
}

void fromFast(::daisy::VelocityCommand& in, msg::VelocityCommand& out) {
  out.uav_id = in.uav_id();
  out.source_id = in.source_id();
  out.stamp_ns = in.stamp_ns();
  out.mode = static_cast<msg::CommandMode>(in.mode());
  out.linear_mps = in.linear_mps();
  out.angular_radps = in.angular_radps();
  out.saturated = in.saturated();
  out.reason = std::move(in.reason());
}

void fromFast(::daisy::UavError& in, msg::UavError& out) {
  out.uav_id = in.uav_id();
  out.source_id = in.source_id();
  out.stamp_ns = in.stamp_ns();
  out.status = static_cast<msg::UavStatus>(in.status());
  out.e_v = in.e_v();
  out.e_omega = in.e_omega();
  out.covariance = in.covariance();
  out.R_prime = in.R_prime();
  out.R_rd = in.R_rd();
  out.m_e = in.m_e();
  out.reference_depth_m = in.reference_depth_m();
  out.depth_ratios = std::move(in.depth_ratios());
  out.detail = std::move(in.detail());
}

void toFast(const msg::SimTruth& in, ::daisy::SimTruth& out) {
  out.entity_id(in.entity_id);
  out.source_id(in.source_id);
  out.kind(static_cast<::daisy::EntityKind>(in.kind));
  out.name(in.name);
  out.stamp_ns(in.stamp_ns);
  toFastPose(in.T_G_E, out.T_G_E());
  out.linear_velocity_mps(in.linear_velocity_mps);
  out.angular_velocity_radps(in.angular_velocity_radps);
}

void fromFast(::daisy::SimTruth& in, msg::SimTruth& out) {
  out.entity_id = in.entity_id();
  out.source_id = in.source_id();
  out.kind = static_cast<msg::EntityKind>(in.kind());
  out.name = std::move(in.name());
  out.stamp_ns = in.stamp_ns();
  fromFastPose(in.T_G_E(), out.T_G_E);
  out.linear_velocity_mps = in.linear_velocity_mps();
  out.angular_velocity_radps = in.angular_velocity_radps();
}

void toFast(const msg::Heartbeat& in, ::daisy::Heartbeat& out) {
  out.service_id(in.service_id);
  out.instance_id(in.instance_id);
  out.service_name(in.service_name);
  out.host(in.host);
  out.pid(in.pid);
  out.stamp_ns(in.stamp_ns);
  out.sequence_number(in.sequence_number);
  out.state(static_cast<::daisy::ServiceState>(in.state));
  out.detail(in.detail);
  auto& counters = out.counters();
  counters.resize(in.counters.size());
  for (std::size_t i = 0; i < in.counters.size(); ++i) {
    counters[i].name(in.counters[i].name);
    counters[i].value(in.counters[i].value);
  }
}

void fromFast(::daisy::Heartbeat& in, msg::Heartbeat& out) {
  out.service_id = in.service_id();
  out.instance_id = in.instance_id();
  out.service_name = std::move(in.service_name());
  out.host = std::move(in.host());
  out.pid = in.pid();
  out.stamp_ns = in.stamp_ns();
  out.sequence_number = in.sequence_number();
  out.state = static_cast<msg::ServiceState>(in.state());
  out.detail = std::move(in.detail());
  out.counters.resize(in.counters().size());
  for (std::size_t i = 0; i < out.counters.size(); ++i) {
    out.counters[i].name = std::move(in.counters()[i].name());
    out.counters[i].value = in.counters()[i].value();
  }
}

}  // namespace daisy::transport::fastdds
