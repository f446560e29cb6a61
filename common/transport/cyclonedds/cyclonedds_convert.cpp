#include "transport/cyclonedds/cyclonedds_convert.hpp"

#include <algorithm>
#include <array>
#include <cstring>

namespace daisy::transport::cyclonedds {
namespace {

char* view(const std::string& s) { return const_cast<char*>(s.c_str()); }
std::string copyString(const char* s) { return s == nullptr ? std::string() : std::string(s); }

template <class Seq, class Element>
void viewSequence(const std::vector<Element>& in, Seq& out) {
  out._maximum = static_cast<uint32_t>(in.size());
  out._length = static_cast<uint32_t>(in.size());
  out._buffer = in.empty() ? nullptr : const_cast<Element*>(in.data());
  out._release = false;
}

template <class Seq, class Element>
void copySequence(const Seq& in, std::vector<Element>& out) {
  if (in._buffer == nullptr) {
    out.clear();
    return;
  }
  out.assign(in._buffer, in._buffer + in._length);
}

template <std::size_t N>
void toArray(const double (&in)[N], std::array<double, N>& out) {
  std::copy(std::begin(in), std::end(in), out.begin());
}
template <std::size_t N>
void toC(const std::array<double, N>& in, double (&out)[N]) {
  std::copy(in.begin(), in.end(), std::begin(out));
}

void toCPose(const msg::Pose& in, daisy_Pose& out) {
  toC(in.position_m, out.position_m);
  toC(in.quaternion_wxyz, out.quaternion_wxyz);
}
void fromCPose(const daisy_Pose& in, msg::Pose& out) {
  toArray(in.position_m, out.position_m);
  toArray(in.quaternion_wxyz, out.quaternion_wxyz);
}

void toCObservation(const msg::TargetObservation& t, daisy_TargetObservation& c) {
  c.target_id = t.target_id;
  c.family = view(t.family);
  c.code = t.code;
  toC(t.corners_px, c.corners_px);
  toC(t.corner_covariance_px2, c.corner_covariance_px2);
}
void fromCObservation(const daisy_TargetObservation& c, msg::TargetObservation& t) {
  t.target_id = c.target_id;
  t.family = copyString(c.family);
  t.code = c.code;
  toArray(c.corners_px, t.corners_px);
  toArray(c.corner_covariance_px2, t.corner_covariance_px2);
}
void toCCandidate(const msg::DecompositionCandidate& m, daisy_DecompositionCandidate& c) {
  toC(m.R, c.R);
  toC(m.x_h, c.x_h);
  toC(m.n, c.n);
  c.reprojection_error_px = m.reprojection_error_px;
  c.visible = m.visible;
}
void fromCCandidate(const daisy_DecompositionCandidate& c, msg::DecompositionCandidate& m) {
  toArray(c.R, m.R);
  toArray(c.x_h, m.x_h);
  toArray(c.n, m.n);
  m.reprojection_error_px = c.reprojection_error_px;
  m.visible = c.visible;
}
void toCPlane(const msg::UavPlaneHomography& in, daisy_UavPlaneHomography& out,
              std::vector<daisy_DecompositionCandidate>& scratch) {
  toC(in.G, out.G);
  toC(in.H, out.H);
  toC(in.alpha, out.alpha);
  toCCandidate(in.known_normal, out.known_normal);
  scratch.resize(in.candidates.size());
  for (std::size_t i = 0; i < in.candidates.size(); ++i) toCCandidate(in.candidates[i], scratch[i]);
  viewSequence(scratch, out.candidates);
  out.chosen_index = in.chosen_index;
  out.margin = in.margin;
}
void fromCPlane(const daisy_UavPlaneHomography& in, msg::UavPlaneHomography& out) {
  toArray(in.G, out.G);
  toArray(in.H, out.H);
  toArray(in.alpha, out.alpha);
  fromCCandidate(in.known_normal, out.known_normal);
  const std::uint32_t n = in.candidates._buffer == nullptr ? 0 : in.candidates._length;
  out.candidates.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) fromCCandidate(in.candidates._buffer[i], out.candidates[i]);
  out.chosen_index = in.chosen_index;
  out.margin = in.margin;
}

}  // namespace

void toCyclone(const msg::Image& in, daisy_Image& out, CycloneScratch&) {
  out.camera_id = in.camera_id;
  out.vehicle_id = in.vehicle_id;
  out.stamp_ns = in.stamp_ns;
  out.sequence_number = in.sequence_number;
  out.width_px = in.width_px;
  out.height_px = in.height_px;
  out.step_bytes = in.step_bytes;
  out.encoding = view(in.encoding);
  viewSequence(in.pixels, out.pixels);
}

void fromCyclone(const daisy_Image& in, msg::Image& out) {
  out.camera_id = in.camera_id;
  out.vehicle_id = in.vehicle_id;
  out.stamp_ns = in.stamp_ns;
  out.sequence_number = in.sequence_number;
  out.width_px = in.width_px;
  out.height_px = in.height_px;
  out.step_bytes = in.step_bytes;
  out.encoding = copyString(in.encoding);
  copySequence(in.pixels, out.pixels);
}

void toCyclone(const msg::CameraInfo& in, daisy_CameraInfo& out, CycloneScratch&) {
  out.camera_id = in.camera_id;
  out.vehicle_id = in.vehicle_id;
  out.camera_name = view(in.camera_name);
  out.stamp_ns = in.stamp_ns;
  out.width_px = in.width_px;
  out.height_px = in.height_px;
  out.fx_px = in.fx_px;
  out.fy_px = in.fy_px;
  out.cx_px = in.cx_px;
  out.cy_px = in.cy_px;
  out.skew_px = in.skew_px;
  viewSequence(in.distortion, out.distortion);
  toCPose(in.T_V_C, out.T_V_C);
}

void fromCyclone(const daisy_CameraInfo& in, msg::CameraInfo& out) {
  out.camera_id = in.camera_id;
  out.vehicle_id = in.vehicle_id;
  out.camera_name = copyString(in.camera_name);
  out.stamp_ns = in.stamp_ns;
  out.width_px = in.width_px;
  out.height_px = in.height_px;
  out.fx_px = in.fx_px;
  out.fy_px = in.fy_px;
  out.cx_px = in.cx_px;
  out.cy_px = in.cy_px;
  out.skew_px = in.skew_px;
  copySequence(in.distortion, out.distortion);
  fromCPose(in.T_V_C, out.T_V_C);
}

void toCyclone(const msg::FrameFeatures& in, daisy_FrameFeatures& out, CycloneScratch& scratch) {
  out.camera_id = in.camera_id;
  out.vehicle_id = in.vehicle_id;
  out.stamp_ns = in.stamp_ns;
  out.sequence_number = in.sequence_number;
  scratch.targets.resize(in.targets.size());
  for (std::size_t i = 0; i < in.targets.size(); ++i) {
    toCObservation(in.targets[i], scratch.targets[i]);
  }
  viewSequence(scratch.targets, out.targets);
}

void fromCyclone(const daisy_FrameFeatures& in, msg::FrameFeatures& out) {
  out.camera_id = in.camera_id;
  out.vehicle_id = in.vehicle_id;
  out.stamp_ns = in.stamp_ns;
  out.sequence_number = in.sequence_number;
  const std::uint32_t n = in.targets._buffer == nullptr ? 0 : in.targets._length;
  out.targets.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    fromCObservation(in.targets._buffer[i], out.targets[i]);
  }
}

void toCyclone(const msg::HomographyEstimate& in, daisy_HomographyEstimate& out, CycloneScratch& scratch) {
  out.camera_id = in.camera_id;
  out.vehicle_id = in.vehicle_id;
  out.target_id = in.target_id;
  out.reference_camera_id = in.reference_camera_id;
  out.stamp_ns = in.stamp_ns;
  out.sequence_number = in.sequence_number;
  toC(in.G, out.G);
  toC(in.H, out.H);
  toC(in.G_plane, out.G_plane);
  out.alpha = in.alpha;
  out.reference_distance_m = in.reference_distance_m;
  scratch.candidates.resize(in.candidates.size());
  for (std::size_t i = 0; i < in.candidates.size(); ++i) {
    toCCandidate(in.candidates[i], scratch.candidates[i]);
  }
  viewSequence(scratch.candidates, out.candidates);
  out.chosen_index = in.chosen_index;
  out.margin = in.margin;
  out.choice_reason = view(in.choice_reason);
}

void fromCyclone(const daisy_HomographyEstimate& in, msg::HomographyEstimate& out) {
  out.camera_id = in.camera_id;
  out.vehicle_id = in.vehicle_id;
  out.target_id = in.target_id;
  out.reference_camera_id = in.reference_camera_id;
  out.stamp_ns = in.stamp_ns;
  out.sequence_number = in.sequence_number;
  toArray(in.G, out.G);
  toArray(in.H, out.H);
  toArray(in.G_plane, out.G_plane);
  out.alpha = in.alpha;
  out.reference_distance_m = in.reference_distance_m;
  const std::uint32_t n = in.candidates._buffer == nullptr ? 0 : in.candidates._length;
  out.candidates.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) fromCCandidate(in.candidates._buffer[i], out.candidates[i]);
  out.chosen_index = in.chosen_index;
  out.margin = in.margin;
  out.choice_reason = copyString(in.choice_reason);
}

void toCyclone(const msg::VehiclePose& in, daisy_VehiclePose& out, CycloneScratch& scratch) {
  out.vehicle_id = in.vehicle_id;
  out.source_id = in.source_id;
  out.stamp_ns = in.stamp_ns;
  toCPose(in.T_G_V, out.T_G_V);
  toC(in.covariance, out.covariance);
  scratch.sources.resize(in.sources.size());
  for (std::size_t i = 0; i < in.sources.size(); ++i) {
    scratch.sources[i].target_id = in.sources[i].target_id;
    scratch.sources[i].camera_id = in.sources[i].camera_id;
    scratch.sources[i].paper_case = in.sources[i].paper_case;
  }
  viewSequence(scratch.sources, out.sources);
  out.status = static_cast<daisy_PoseStatus>(in.status);
  out.coasted_s = in.coasted_s;
}

void fromCyclone(const daisy_VehiclePose& in, msg::VehiclePose& out) {
  out.vehicle_id = in.vehicle_id;
  out.source_id = in.source_id;
  out.stamp_ns = in.stamp_ns;
  fromCPose(in.T_G_V, out.T_G_V);
  toArray(in.covariance, out.covariance);
  const std::uint32_t n = in.sources._buffer == nullptr ? 0 : in.sources._length;
  out.sources.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    out.sources[i].target_id = in.sources._buffer[i].target_id;
    out.sources[i].camera_id = in.sources._buffer[i].camera_id;
    out.sources[i].paper_case = in.sources._buffer[i].paper_case;
  }
  out.status = static_cast<msg::PoseStatus>(in.status);
  out.coasted_s = in.coasted_s;
}

void toCyclone(const msg::Odometry& in, daisy_Odometry& out, CycloneScratch&) {
  out.vehicle_id = in.vehicle_id;
  out.source_id = in.source_id;
  out.stamp_ns = in.stamp_ns;
  toCPose(in.T_O_V, out.T_O_V);
  toC(in.linear_mps, out.linear_mps);
  toC(in.angular_radps, out.angular_radps);
  toC(in.covariance, out.covariance);
}

void fromCyclone(const daisy_Odometry& in, msg::Odometry& out) {
  out.vehicle_id = in.vehicle_id;
  out.source_id = in.source_id;
  out.stamp_ns = in.stamp_ns;
  fromCPose(in.T_O_V, out.T_O_V);
  toArray(in.linear_mps, out.linear_mps);
  toArray(in.angular_radps, out.angular_radps);
  toArray(in.covariance, out.covariance);
}

void toCyclone(const msg::TargetEstimate& in, daisy_TargetEstimate& out, CycloneScratch&) {
  out.target_id = in.target_id;
  out.source_id = in.source_id;
  out.target_name = view(in.target_name);
  out.family = view(in.family);
  out.code = in.code;
  out.size_m = in.size_m;
  out.stamp_ns = in.stamp_ns;
  toCPose(in.T_G_T, out.T_G_T);
  toC(in.covariance, out.covariance);
  out.status = static_cast<daisy_TargetStatus>(in.status);
  out.observation_count = in.observation_count;
  out.revision = in.revision;
}

void fromCyclone(const daisy_TargetEstimate& in, msg::TargetEstimate& out) {
  out.target_id = in.target_id;
  out.source_id = in.source_id;
  out.target_name = copyString(in.target_name);
  out.family = copyString(in.family);
  out.code = in.code;
  out.size_m = in.size_m;
  out.stamp_ns = in.stamp_ns;
  fromCPose(in.T_G_T, out.T_G_T);
  toArray(in.covariance, out.covariance);
  out.status = static_cast<msg::TargetStatus>(in.status);
  out.observation_count = in.observation_count;
  out.revision = in.revision;
}

void toCyclone(const msg::UavHomography& in, daisy_UavHomography& out, CycloneScratch& scratch) {
  out.uav_id = in.uav_id;
  out.camera_id = in.camera_id;
  out.vehicle_id = in.vehicle_id;
  out.stamp_ns = in.stamp_ns;
  out.sequence_number = in.sequence_number;
  out.status = static_cast<daisy_UavStatus>(in.status);
  out.detail = view(in.detail);
  toCObservation(in.drone, out.drone);
  toCObservation(in.reference, out.reference);
  toCObservation(in.desired, out.desired);
  toCObservation(in.reference_apriori, out.reference_apriori);
  toC(in.R_star_r, out.R_star_r);
  out.reference_depth_m = in.reference_depth_m;
  toCPlane(in.G, out.G, scratch.candidates);
  toCPlane(in.G_rd, out.G_rd, scratch.candidates_rd);
  toCPlane(in.G_r, out.G_r, scratch.candidates_r);
}

void fromCyclone(const daisy_UavHomography& in, msg::UavHomography& out) {
  out.uav_id = in.uav_id;
  out.camera_id = in.camera_id;
  out.vehicle_id = in.vehicle_id;
  out.stamp_ns = in.stamp_ns;
  out.sequence_number = in.sequence_number;
  out.status = static_cast<msg::UavStatus>(in.status);
  out.detail = copyString(in.detail);
  fromCObservation(in.drone, out.drone);
  fromCObservation(in.reference, out.reference);
  fromCObservation(in.desired, out.desired);
  fromCObservation(in.reference_apriori, out.reference_apriori);
  toArray(in.R_star_r, out.R_star_r);
  out.reference_depth_m = in.reference_depth_m;
  fromCPlane(in.G, out.G);
  fromCPlane(in.G_rd, out.G_rd);
  fromCPlane(in.G_r, out.G_r);
}

void toCyclone(const msg::UavError& in, daisy_UavError& out, CycloneScratch&) {
  out.uav_id = in.uav_id;
  out.source_id = in.source_id;
  out.stamp_ns = in.stamp_ns;
  out.status = static_cast<daisy_UavStatus>(in.status);
  toC(in.e_v, out.e_v);
  toC(in.e_omega, out.e_omega);
  toC(in.covariance, out.covariance);
  toC(in.R_prime, out.R_prime);
  toC(in.R_rd, out.R_rd);
  toC(in.m_e, out.m_e);
  out.reference_depth_m = in.reference_depth_m;
  viewSequence(in.depth_ratios, out.depth_ratios);
  out.detail = view(in.detail);
}

void toCyclone(const msg::VelocityCommand& in, daisy_VelocityCommand& out, CycloneScratch&) {
  out.uav_id = in.uav_id;
  out.source_id = in.source_id;
  out.stamp_ns = in.stamp_ns;
  out.mode = static_cast<daisy_CommandMode>(in.mode);
  toC(in.linear_mps, out.linear_mps);
  toC(in.angular_radps, out.angular_radps);
  out.saturated = in.saturated;
  out.reason = view(in.reason);
}

void fromCyclone(const daisy_VelocityCommand& in, msg::VelocityCommand& out) {
  out.uav_id = in.uav_id;
  out.source_id = in.source_id;
  out.stamp_ns = in.stamp_ns;
  out.mode = static_cast<msg::CommandMode>(in.mode);
  toArray(in.linear_mps, out.linear_mps);
  toArray(in.angular_radps, out.angular_radps);
  out.saturated = in.saturated;
  out.reason = copyString(in.reason);
}

void fromCyclone(const daisy_UavError& in, msg::UavError& out) {
  out.uav_id = in.uav_id;
  out.source_id = in.source_id;
  out.stamp_ns = in.stamp_ns;
  out.status = static_cast<msg::UavStatus>(in.status);
  toArray(in.e_v, out.e_v);
  toArray(in.e_omega, out.e_omega);
  toArray(in.covariance, out.covariance);
  toArray(in.R_prime, out.R_prime);
  toArray(in.R_rd, out.R_rd);
  toArray(in.m_e, out.m_e);
  out.reference_depth_m = in.reference_depth_m;
  copySequence(in.depth_ratios, out.depth_ratios);
  out.detail = copyString(in.detail);
}

void toCyclone(const msg::SimTruth& in, daisy_SimTruth& out, CycloneScratch&) {
  out.entity_id = in.entity_id;
  out.source_id = in.source_id;
  out.kind = static_cast<daisy_EntityKind>(in.kind);
  out.name = view(in.name);
  out.stamp_ns = in.stamp_ns;
  toCPose(in.T_G_E, out.T_G_E);
  toC(in.linear_velocity_mps, out.linear_velocity_mps);
  toC(in.angular_velocity_radps, out.angular_velocity_radps);
}

void fromCyclone(const daisy_SimTruth& in, msg::SimTruth& out) {
  out.entity_id = in.entity_id;
  out.source_id = in.source_id;
  out.kind = static_cast<msg::EntityKind>(in.kind);
  out.name = copyString(in.name);
  out.stamp_ns = in.stamp_ns;
  fromCPose(in.T_G_E, out.T_G_E);
  toArray(in.linear_velocity_mps, out.linear_velocity_mps);
  toArray(in.angular_velocity_radps, out.angular_velocity_radps);
}

void toCyclone(const msg::Heartbeat& in, daisy_Heartbeat& out, CycloneScratch& scratch) {
  out.service_id = in.service_id;
  out.instance_id = in.instance_id;
  out.service_name = view(in.service_name);
  out.host = view(in.host);
  out.pid = in.pid;
  out.stamp_ns = in.stamp_ns;
  out.sequence_number = in.sequence_number;
  out.state = static_cast<daisy_ServiceState>(in.state);
  out.detail = view(in.detail);
  scratch.counters.resize(in.counters.size());
  for (std::size_t i = 0; i < in.counters.size(); ++i) {
    scratch.counters[i].name = view(in.counters[i].name);
    scratch.counters[i].value = in.counters[i].value;
  }
  viewSequence(scratch.counters, out.counters);
}

void fromCyclone(const daisy_Heartbeat& in, msg::Heartbeat& out) {
  out.service_id = in.service_id;
  out.instance_id = in.instance_id;
  out.service_name = copyString(in.service_name);
  out.host = copyString(in.host);
  out.pid = in.pid;
  out.stamp_ns = in.stamp_ns;
  out.sequence_number = in.sequence_number;
  out.state = static_cast<msg::ServiceState>(in.state);
  out.detail = copyString(in.detail);
  const std::uint32_t n = in.counters._buffer == nullptr ? 0 : in.counters._length;
  out.counters.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    out.counters[i].name = copyString(in.counters._buffer[i].name);
    out.counters[i].value = in.counters._buffer[i].value;
  }
}

}  // namespace daisy::transport::cyclonedds
