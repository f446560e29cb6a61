#include "runtime/site_cameras.hpp"

#include <Eigen/Geometry>

#include "runtime/ids.hpp"

namespace daisy::runtime {

std::vector<msg::CameraInfo> siteCameras(const scenario::Scenario& site, const std::string& vehicle_name) {
  std::vector<msg::CameraInfo> out;
  for (const auto& vehicle : site.vehicles) {
    if (vehicle.id != vehicle_name) continue;
    for (const auto& camera : vehicle.cameras) {
      msg::CameraInfo info;
      info.camera_id = stableId(camera.id);
      info.vehicle_id = stableId(vehicle.id);
      info.camera_name = camera.id;
      info.width_px = static_cast<std::uint32_t>(camera.intrinsics.width_px);
      info.height_px = static_cast<std::uint32_t>(camera.intrinsics.height_px);
      info.fx_px = camera.intrinsics.fx;
      info.fy_px = camera.intrinsics.fy;
      info.cx_px = camera.intrinsics.cx;
      info.cy_px = camera.intrinsics.cy;
      info.distortion.assign(camera.intrinsics.distortion.begin(), camera.intrinsics.distortion.end());
      const Eigen::Quaterniond q(camera.T_V_C.linear());
      info.T_V_C.position_m = {camera.T_V_C.translation().x(), camera.T_V_C.translation().y(),
                               camera.T_V_C.translation().z()};
      info.T_V_C.quaternion_wxyz = {q.w(), q.x(), q.y(), q.z()};
      out.push_back(std::move(info));
    }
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
