#include "runtime/site_cameras.hpp"

#include "runtime/ids.hpp"
#include "runtime/pose_message.hpp"

namespace daisy::runtime {

msg::CameraInfo cameraInfoOf(std::uint64_t camera_id, std::uint64_t vehicle_id, const std::string& camera_name,
                             const geometry::CameraModel& model, const geometry::Pose& T_V_C, std::int64_t stamp_ns) {
  msg::CameraInfo info;
  info.camera_id = camera_id;
  info.vehicle_id = vehicle_id;
  info.camera_name = camera_name;
  info.stamp_ns = stamp_ns;
  info.width_px = static_cast<std::uint32_t>(model.width_px);
  info.height_px = static_cast<std::uint32_t>(model.height_px);
  info.fx_px = model.fx;
  info.fy_px = model.fy;
  info.cx_px = model.cx;
  info.cy_px = model.cy;
  info.distortion.assign(model.distortion.begin(), model.distortion.end());
  info.T_V_C = toMessage(T_V_C);
  return info;
}

std::vector<msg::CameraInfo> siteCameras(const scenario::Scenario& site, const std::string& vehicle_name) {
  std::vector<msg::CameraInfo> out;
  for (const auto& vehicle : site.vehicles) {
    if (vehicle.id != vehicle_name) continue;
    for (const auto& camera : vehicle.cameras)
      out.push_back(cameraInfoOf(stableId(camera.id), stableId(vehicle.id), camera.id, camera.intrinsics, camera.T_V_C, 0));
  }
  return out;
}

std::string vehicleOfCamera(const scenario::Scenario& site, const std::string& camera_name) {
  for (const auto& vehicle : site.vehicles)
    for (const auto& camera : vehicle.cameras)
      if (camera.id == camera_name) return vehicle.id;
  return {};
}

}  // namespace daisy::runtime
