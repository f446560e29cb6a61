#include "localization/site.hpp"

#include "geometry/target_corners.hpp"
#include "runtime/ids.hpp"

namespace daisy::localization {

const char* familyName(scenario::TargetFamily family) {
  return family == scenario::TargetFamily::kAprilTag36h11 ? runtime::kAprilTagFamily.data()
                                                          : runtime::kColourFamily.data();
}

std::optional<scenario::TargetFamily> familyFromName(const std::string& name) {
  if (name == runtime::kAprilTagFamily) return scenario::TargetFamily::kAprilTag36h11;
  if (name == runtime::kColourFamily) return scenario::TargetFamily::kRectangle;
  return std::nullopt;
}

std::uint64_t targetId(scenario::TargetFamily family, std::uint32_t code) {
  return runtime::targetKey(familyName(family), code);
}

std::uint32_t targetCode(const scenario::Target& target) {
  return target.family == scenario::TargetFamily::kAprilTag36h11 ? static_cast<std::uint32_t>(target.code)
                                                                 : static_cast<std::uint32_t>(target.colour);
}

std::uint64_t targetId(const scenario::Target& target) { return targetId(target.family, targetCode(target)); }

std::vector<SiteTarget> siteTargets(const scenario::Scenario& site) {
  std::vector<SiteTarget> out;
  out.reserve(site.targets.size());
  for (const auto& t : site.targets) {
    SiteTarget target;
    target.info.family = familyName(t.family);
    target.info.code = targetCode(t);
    target.info.target_id = targetId(t);
    target.info.name = t.id;
    target.info.width_m = t.width_m;
    target.info.height_m = t.height_m;
    target.corners_T = geometry::targetCorners(t.width_m, t.height_m);
    if (t.surveyed) target.surveyed_T_G_T = t.T_G_T;  // the only pose a service may read
    out.push_back(std::move(target));
  }
  return out;
}

std::optional<SiteVehicle> siteVehicle(const scenario::Scenario& site, const std::string& name) {
  for (const auto& v : site.vehicles) {
    if (v.id != name) continue;
    return SiteVehicle{v.id, runtime::stableId(v.id), v.kind == scenario::VehicleKind::kAir};
  }
  return std::nullopt;
}

std::vector<CameraCalibration> siteCameras(const scenario::Scenario& site, const std::string& vehicle_name) {
  std::vector<CameraCalibration> out;
  for (const auto& vehicle : site.vehicles) {
    if (vehicle.id != vehicle_name) continue;
    for (const auto& camera : vehicle.cameras)
      out.push_back(calibrationOf(runtime::stableId(camera.id), runtime::stableId(vehicle.id), camera.id,
                                  camera.intrinsics, camera.T_V_C));
  }
  return out;
}

std::string vehicleOfCamera(const scenario::Scenario& site, const std::string& camera_name) {
  for (const auto& vehicle : site.vehicles)
    for (const auto& camera : vehicle.cameras)
      if (camera.id == camera_name) return vehicle.id;
  return {};
}

}  // namespace daisy::localization
