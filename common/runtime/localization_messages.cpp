#include "runtime/localization_messages.hpp"

#include <limits>

#include "runtime/matrix_message.hpp"
#include "runtime/pose_message.hpp"

namespace daisy::runtime {
namespace {

std::array<double, 36> rowMajorSymmetric(const mapping::Matrix6& M) {
  return rowMajor(localization::symmetric(M));
}

mapping::Matrix6 matrix6FromRowMajor(const std::array<double, 36>& a) {
  mapping::Matrix6 M;
  for (int k = 0; k < 36; ++k) M(k / 6, k % 6) = a[static_cast<std::size_t>(k)];
  return M;
}

std::array<double, 9> rowMajorOr0(const std::optional<Eigen::Matrix3d>& M) {
  return M ? rowMajor(*M) : std::array<double, 9>{};
}

/// A wire matrix left all zero means "not computed".
std::optional<Eigen::Matrix3d> optionalMatrix(const std::array<double, 9>& a) {
  const Eigen::Matrix3d M = matrixFromRowMajor(a);
  if (M.isZero(0)) return std::nullopt;
  return M;
}

msg::DecompositionCandidate toMessage(const localization::UavDecompositionCandidate& c) {
  msg::DecompositionCandidate out;
  out.R = rowMajor(c.R);
  out.x_h = asArray(c.x_h);
  out.n = asArray(c.n);
  out.reprojection_error_px = c.reprojection_error_px;
  out.visible = c.visible;
  return out;
}

localization::UavDecompositionCandidate toCandidate(const msg::DecompositionCandidate& c) {
  localization::UavDecompositionCandidate out;
  out.R = matrixFromRowMajor(c.R);
  out.x_h = asVector(c.x_h);
  out.n = asVector(c.n);
  out.reprojection_error_px = c.reprojection_error_px;
  out.visible = c.visible;
  return out;
}

msg::UavPlaneHomography toMessage(const localization::UavPlaneHomography& p) {
  msg::UavPlaneHomography out;
  out.G = rowMajor(p.G);
  out.H = rowMajor(p.H);
  out.alpha = p.alpha;
  out.known_normal = toMessage(p.known_normal);
  for (const auto& c : p.candidates) out.candidates.push_back(toMessage(c));
  out.chosen_index = p.chosen_index;
  out.margin = p.margin_rad;
  return out;
}

localization::UavPlaneHomography toPlaneHomography(const msg::UavPlaneHomography& p) {
  localization::UavPlaneHomography out;
  out.G = matrixFromRowMajor(p.G);
  out.H = matrixFromRowMajor(p.H);
  out.alpha = p.alpha;
  out.known_normal = toCandidate(p.known_normal);
  for (const auto& c : p.candidates) out.candidates.push_back(toCandidate(c));
  out.chosen_index = p.chosen_index;
  out.margin_rad = p.margin;
  return out;
}

std::optional<localization::TargetView> seenView(const msg::TargetObservation& o) {
  if (o.target_id == 0) return std::nullopt;
  return toTargetView(o);
}

}  // namespace

msg::TargetStatus toMessage(mapping::TargetStatus status) {
  switch (status) {
    case mapping::TargetStatus::kSurveyed:
      return msg::TargetStatus::kSurveyed;
    case mapping::TargetStatus::kChained:
      return msg::TargetStatus::kChained;
    case mapping::TargetStatus::kCalibrated:
      return msg::TargetStatus::kCalibrated;
    case mapping::TargetStatus::kUnknown:
      break;
  }
  return msg::TargetStatus::kUnknown;
}

mapping::TargetStatus toTargetStatus(msg::TargetStatus status) {
  switch (status) {
    case msg::TargetStatus::kSurveyed:
      return mapping::TargetStatus::kSurveyed;
    case msg::TargetStatus::kChained:
      return mapping::TargetStatus::kChained;
    case msg::TargetStatus::kCalibrated:
      return mapping::TargetStatus::kCalibrated;
    default:
      return mapping::TargetStatus::kUnknown;
  }
}

localization::CameraCalibration toCalibration(const msg::CameraInfo& info) {
  localization::CameraCalibration c;
  c.camera_id = info.camera_id;
  c.vehicle_id = info.vehicle_id;
  c.name = info.camera_name;
  c.width_px = info.width_px;
  c.height_px = info.height_px;
  c.fx_px = info.fx_px;
  c.fy_px = info.fy_px;
  c.cx_px = info.cx_px;
  c.cy_px = info.cy_px;
  c.skew_px = info.skew_px;
  c.distortion = info.distortion;
  c.position_V_C_m = asVector(info.T_V_C.position_m);
  const auto& q = info.T_V_C.quaternion_wxyz;
  c.quaternion_V_C_wxyz = Eigen::Vector4d(q[0], q[1], q[2], q[3]);
  return c;
}

msg::CameraInfo toMessage(const localization::CameraCalibration& c, std::int64_t stamp_ns) {
  msg::CameraInfo info;
  info.camera_id = c.camera_id;
  info.vehicle_id = c.vehicle_id;
  info.camera_name = c.name;
  info.stamp_ns = stamp_ns;
  info.width_px = c.width_px;
  info.height_px = c.height_px;
  info.fx_px = c.fx_px;
  info.fy_px = c.fy_px;
  info.cx_px = c.cx_px;
  info.cy_px = c.cy_px;
  info.skew_px = c.skew_px;
  info.distortion = c.distortion;
  info.T_V_C.position_m = asArray(c.position_V_C_m);
  const Eigen::Vector4d& q = c.quaternion_V_C_wxyz;
  info.T_V_C.quaternion_wxyz = {q[0], q[1], q[2], q[3]};
  return info;
}

localization::TargetView toTargetView(const msg::TargetObservation& o) {
  localization::TargetView v;
  v.target_id = o.target_id;
  v.family = o.family;
  v.code = o.code;
  for (std::size_t k = 0; k < 4; ++k) {
    v.corners_px[k] = Eigen::Vector2d(o.corners_px[2 * k], o.corners_px[2 * k + 1]);
    const double* c = &o.corner_covariance_px2[4 * k];
    v.covariances_px2[k] << c[0], c[1], c[2], c[3];
  }
  return v;
}

msg::TargetObservation toMessage(const localization::TargetView& v) {
  msg::TargetObservation o;
  o.target_id = v.target_id;
  o.family = v.family;
  o.code = v.code;
  for (std::size_t k = 0; k < 4; ++k) {
    o.corners_px[2 * k] = v.corners_px[k].x();
    o.corners_px[2 * k + 1] = v.corners_px[k].y();
    const Eigen::Matrix2d& c = v.covariances_px2[k];
    o.corner_covariance_px2[4 * k] = c(0, 0);
    o.corner_covariance_px2[4 * k + 1] = c(0, 1);
    o.corner_covariance_px2[4 * k + 2] = c(1, 0);
    o.corner_covariance_px2[4 * k + 3] = c(1, 1);
  }
  return o;
}

localization::FrameObservations toFrameObservations(const msg::FrameFeatures& f) {
  localization::FrameObservations out;
  out.camera_id = f.camera_id;
  out.vehicle_id = f.vehicle_id;
  out.stamp_ns = f.stamp_ns;
  out.sequence_number = f.sequence_number;
  out.targets.reserve(f.targets.size());
  for (const auto& t : f.targets) out.targets.push_back(toTargetView(t));
  return out;
}

msg::FrameFeatures toMessage(const localization::FrameObservations& o) {
  msg::FrameFeatures out;
  out.camera_id = o.camera_id;
  out.vehicle_id = o.vehicle_id;
  out.stamp_ns = o.stamp_ns;
  out.sequence_number = o.sequence_number;
  out.targets.reserve(o.targets.size());
  for (const auto& t : o.targets) out.targets.push_back(toMessage(t));
  return out;
}

localization::StampedHomography toStampedHomography(const msg::HomographyEstimate& e) {
  localization::StampedHomography out;
  out.camera_id = e.camera_id;
  out.vehicle_id = e.vehicle_id;
  out.reference_camera_id = e.reference_camera_id;
  out.stamp_ns = e.stamp_ns;
  out.sequence_number = e.sequence_number;
  localization::TargetHomography& h = out.homography;
  h.target_id = e.target_id;
  h.detail = e.choice_reason;
  h.G_plane = optionalMatrix(e.G_plane);
  h.G = optionalMatrix(e.G);
  // The wire carries the choice only as its reason for people: what it implies.
  using localization::HomographyChoice;
  h.choice = e.chosen_index >= 0 ? HomographyChoice::kChosen
             : h.G               ? HomographyChoice::kNoPositiveDepth
             : h.G_plane         ? HomographyChoice::kNotCalibrated
                                 : HomographyChoice::kDegenerateCorners;
  h.H = optionalMatrix(e.H);
  h.alpha = e.alpha;
  h.reference_distance_m = e.reference_distance_m;
  for (const auto& c : e.candidates) {
    localization::DecompositionCandidate candidate;
    candidate.R = matrixFromRowMajor(c.R);
    candidate.x_h = asVector(c.x_h);
    candidate.n = asVector(c.n);
    candidate.reprojection_error_px = c.reprojection_error_px;
    candidate.visible = c.visible;
    h.candidates.push_back(candidate);
  }
  h.chosen_index = e.chosen_index;
  h.margin = e.margin;
  return out;
}

msg::HomographyEstimate toMessage(const localization::StampedHomography& s) {
  const localization::TargetHomography& h = s.homography;
  msg::HomographyEstimate e;
  e.camera_id = s.camera_id;
  e.target_id = h.target_id;
  e.vehicle_id = s.vehicle_id;
  e.reference_camera_id = s.reference_camera_id;
  e.stamp_ns = s.stamp_ns;
  e.sequence_number = s.sequence_number;
  e.G = rowMajorOr0(h.G);
  e.H = rowMajorOr0(h.H);
  e.G_plane = rowMajorOr0(h.G_plane);
  e.alpha = h.alpha;
  e.reference_distance_m = h.reference_distance_m;
  for (const auto& candidate : h.candidates) {
    msg::DecompositionCandidate c;
    c.R = rowMajor(candidate.R);
    c.x_h = asArray(candidate.x_h);
    c.n = asArray(candidate.n);
    c.reprojection_error_px = candidate.reprojection_error_px;
    c.visible = candidate.visible;
    e.candidates.push_back(c);
  }
  e.chosen_index = h.chosen_index;
  e.margin = h.margin;
  e.choice_reason = h.detail;
  return e;
}

mapping::ExternalEstimate toExternalEstimate(const msg::TargetEstimate& e) {
  mapping::ExternalEstimate out;
  out.source_id = e.source_id;
  out.status = toTargetStatus(e.status);
  out.T_G_T = toPose(e.T_G_T);
  out.covariance = matrix6FromRowMajor(e.covariance);
  out.observation_count = static_cast<int>(e.observation_count);
  out.revision = e.revision;
  out.stamp_ns = e.stamp_ns;
  return out;
}

localization::OdometrySample toOdometrySample(const msg::Odometry& odometry) {
  localization::OdometrySample out;
  out.stamp_ns = odometry.stamp_ns;
  out.T_O_V = toPose(odometry.T_O_V);
  out.twist_covariance = matrix6FromRowMajor(odometry.covariance);
  return out;
}

msg::TargetEstimate toMessage(const mapping::MapEntry& entry, std::uint64_t source_id,
                              std::int64_t fallback_stamp_ns) {
  msg::TargetEstimate out;
  out.target_id = entry.info.target_id;
  out.source_id = source_id;
  out.target_name = entry.info.name;
  out.family = entry.info.family;
  out.code = entry.info.code;
  out.size_m = entry.info.width_m;
  out.stamp_ns = entry.stamp_ns > 0 ? entry.stamp_ns : fallback_stamp_ns;
  out.T_G_T = toMessage(entry.T_G_T);
  out.covariance = rowMajorSymmetric(entry.covariance);
  out.status = toMessage(entry.status);
  out.observation_count = static_cast<std::uint32_t>(entry.observation_count);
  out.revision = entry.revision;
  return out;
}

msg::VehiclePose toMessage(const localization::VehicleEstimate& estimate, std::uint64_t vehicle_id,
                           std::uint64_t source_id, std::int64_t stamp_ns) {
  msg::VehiclePose pose;
  pose.vehicle_id = vehicle_id;
  pose.source_id = source_id;
  pose.stamp_ns = stamp_ns;
  pose.T_G_V = toMessage(estimate.T_G_V);
  pose.covariance = rowMajorSymmetric(estimate.covariance);
  for (const auto& s : estimate.sources)
    pose.sources.push_back({s.target_id, s.camera_id, static_cast<std::uint8_t>(s.paper_case)});
  pose.status = estimate.coasted_ns > 0 ? msg::PoseStatus::kCoasted : msg::PoseStatus::kMeasured;
  pose.coasted_s = static_cast<double>(estimate.coasted_ns) * 1e-9;
  return pose;
}

localization::UavTrack toUavTrack(msg::UavStatus status) {
  switch (status) {
    case msg::UavStatus::kTracked:
      return localization::UavTrack::kTracked;
    case msg::UavStatus::kLost:
      return localization::UavTrack::kLost;
    case msg::UavStatus::kAmbiguous:
      break;
  }
  return localization::UavTrack::kAmbiguous;
}

msg::UavStatus toMessage(localization::UavTrack track) {
  switch (track) {
    case localization::UavTrack::kTracked:
      return msg::UavStatus::kTracked;
    case localization::UavTrack::kLost:
      return msg::UavStatus::kLost;
    case localization::UavTrack::kAmbiguous:
      break;
  }
  return msg::UavStatus::kAmbiguous;
}

localization::UavHomographySample toUavHomographySample(const msg::UavHomography& h) {
  localization::UavHomographySample out;
  out.uav_id = h.uav_id;
  out.camera_id = h.camera_id;
  out.vehicle_id = h.vehicle_id;
  out.stamp_ns = h.stamp_ns;
  out.sequence_number = h.sequence_number;
  out.status = toUavTrack(h.status);
  out.detail = h.detail;
  out.drone = seenView(h.drone);
  out.reference = seenView(h.reference);
  out.desired = toTargetView(h.desired);
  out.reference_apriori = toTargetView(h.reference_apriori);
  out.R_star_r = matrixFromRowMajor(h.R_star_r);
  out.reference_depth_m = h.reference_depth_m;
  out.G = toPlaneHomography(h.G);
  out.G_rd = toPlaneHomography(h.G_rd);
  out.G_r = toPlaneHomography(h.G_r);
  return out;
}

msg::UavHomography toMessage(const localization::UavHomographySample& s) {
  msg::UavHomography out;
  out.uav_id = s.uav_id;
  out.camera_id = s.camera_id;
  out.vehicle_id = s.vehicle_id;
  out.stamp_ns = s.stamp_ns;
  out.sequence_number = s.sequence_number;
  out.status = toMessage(s.status);
  out.detail = s.detail;
  if (s.drone) out.drone = toMessage(*s.drone);
  if (s.reference) out.reference = toMessage(*s.reference);
  out.desired = toMessage(s.desired);
  out.reference_apriori = toMessage(s.reference_apriori);
  out.R_star_r = rowMajor(s.R_star_r);
  out.reference_depth_m = s.reference_depth_m;
  out.G = toMessage(s.G);
  out.G_rd = toMessage(s.G_rd);
  out.G_r = toMessage(s.G_r);
  return out;
}

msg::UavError toMessage(const localization::UavErrorEstimate& e, std::uint64_t source_id) {
  msg::UavError out;
  out.uav_id = e.uav_id;
  out.source_id = source_id;
  out.stamp_ns = e.stamp_ns;
  out.status = toMessage(e.status);
  out.detail = e.detail;
  out.e_v = asArray(e.e_v);
  out.e_omega = asArray(e.e_omega);
  out.m_e = asArray(e.m_e);
  out.covariance = rowMajor(e.covariance);
  out.R_prime = rowMajor(e.R_prime);
  out.R_rd = rowMajor(e.R_rd);
  out.reference_depth_m = e.reference_depth_m;
  out.depth_ratios = e.depth_ratios;
  return out;
}

}  // namespace daisy::runtime
