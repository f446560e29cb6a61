#include "localization/camera_intake.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace daisy::localization {

CameraCalibration calibrationOf(std::uint64_t camera_id, std::uint64_t vehicle_id, const std::string& name,
                                const geometry::CameraModel& model, const Pose& T_V_C) {
  CameraCalibration c;
  c.camera_id = camera_id;
  c.vehicle_id = vehicle_id;
  c.name = name;
  c.width_px = static_cast<std::uint32_t>(model.width_px);
  c.height_px = static_cast<std::uint32_t>(model.height_px);
  c.fx_px = model.fx;
  c.fy_px = model.fy;
  c.cx_px = model.cx;
  c.cy_px = model.cy;
  c.distortion.assign(model.distortion.begin(), model.distortion.end());
  Eigen::Quaterniond q(T_V_C.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  c.position_V_C_m = T_V_C.translation();
  c.quaternion_V_C_wxyz = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
  return c;
}

const char* toString(CameraDecision decision) {
  switch (decision) {
    case CameraDecision::kAccepted:
      return "camera_info";
    case CameraDecision::kOtherVehicle:
      return "camera_info_other_vehicle";
    case CameraDecision::kOtherCamera:
      return "camera_info_other_camera";
    case CameraDecision::kInvalidIntrinsics:
      return "camera_info_invalid_intrinsics";
    case CameraDecision::kUnsupportedDistortion:
      return "camera_info_unsupported_distortion";
    case CameraDecision::kInvalidMounting:
      return "camera_info_invalid_mounting";
  }
  return "camera_info_invalid";
}

runtime::Disposition dispositionOf(CameraDecision decision) {
  switch (decision) {
    case CameraDecision::kAccepted:
      return runtime::Disposition::kAccepted;
    case CameraDecision::kOtherVehicle:
    case CameraDecision::kOtherCamera:
      return runtime::Disposition::kIgnored;
    default:
      return runtime::Disposition::kDropped;
  }
}

CameraIntake checkCamera(const CameraCalibration& c, std::optional<std::uint64_t> vehicle_id) {
  CameraIntake out;
  if (vehicle_id && c.vehicle_id != *vehicle_id) {
    out.decision = CameraDecision::kOtherVehicle;
    return out;
  }
  const bool finite = std::isfinite(c.fx_px) && std::isfinite(c.fy_px) && std::isfinite(c.cx_px) &&
                      std::isfinite(c.cy_px) && std::isfinite(c.skew_px);
  if (!finite || !(c.fx_px > 0) || !(c.fy_px > 0) || c.width_px == 0 || c.height_px == 0 ||
      c.width_px > kMaxImageSidePx || c.height_px > kMaxImageSidePx) {
    out.decision = CameraDecision::kInvalidIntrinsics;
    return out;
  }
  const auto beyond_five =
      c.distortion.begin() + static_cast<std::ptrdiff_t>(std::min<std::size_t>(5, c.distortion.size()));
  const bool extra = std::any_of(beyond_five, c.distortion.end(), [](double d) { return d != 0.0; });
  const bool finite_distortion =
      std::all_of(c.distortion.begin(), c.distortion.end(), [](double d) { return std::isfinite(d); });
  if (c.skew_px != 0.0 || extra || !finite_distortion) {
    out.decision = CameraDecision::kUnsupportedDistortion;
    return out;
  }
  const double q_norm = c.quaternion_V_C_wxyz.norm();
  if (!c.position_V_C_m.allFinite() || !std::isfinite(q_norm) ||
      std::abs(q_norm - 1.0) > kQuaternionTolerance) {
    out.decision = CameraDecision::kInvalidMounting;
    return out;
  }
  RigCamera camera;
  camera.camera_id = c.camera_id;
  camera.vehicle_id = c.vehicle_id;
  camera.name = c.name;
  camera.model.width_px = static_cast<int>(c.width_px);
  camera.model.height_px = static_cast<int>(c.height_px);
  camera.model.fx = c.fx_px;
  camera.model.fy = c.fy_px;
  camera.model.cx = c.cx_px;
  camera.model.cy = c.cy_px;
  for (std::size_t i = 0; i < 5 && i < c.distortion.size(); ++i) camera.model.distortion[i] = c.distortion[i];
  camera.K = camera.model.K();
  camera.K_inv = camera.K.inverse();
  const Eigen::Vector4d& q = c.quaternion_V_C_wxyz;
  camera.T_V_C.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  camera.T_V_C.translation() = c.position_V_C_m;
  const double axis_x = camera.T_V_C.linear()(0, 2);
  camera.forward = std::abs(axis_x) > 1e-6 ? axis_x > 0 : camera.T_V_C.translation().x() >= 0;
  out.decision = CameraDecision::kAccepted;
  out.camera = camera;
  return out;
}

}  // namespace daisy::localization
