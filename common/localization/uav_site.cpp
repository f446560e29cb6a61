#include "localization/uav_site.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "localization/site.hpp"
#include "runtime/ids.hpp"

namespace daisy::localization {

const UavDrone* UavSite::droneWithTarget(std::uint64_t target_id) const {
  for (const auto& d : drones)
    if (d.target_id == target_id) return &d;
  return nullptr;
}

const UavDrone* UavSite::drone(std::uint64_t uav_id) const {
  for (const auto& d : drones)
    if (d.uav_id == uav_id) return &d;
  return nullptr;
}

bool isMothership(const scenario::Scenario& scenario, const std::string& vehicle) {
  const scenario::Vehicle* self = nullptr;
  for (const auto& v : scenario.vehicles)
    if (v.id == vehicle) self = &v;
  if (self == nullptr || self->kind != scenario::VehicleKind::kAir || self->cameras.empty()) return false;
  for (const auto& t : scenario.targets)
    if (t.mounted() && t.mounted_on != vehicle) return true;
  return false;
}

UavSiteResult uavSiteFrom(const scenario::Scenario& scenario, const std::string& vehicle,
                          const GoalContents* goal) {
  UavSiteResult out;
  auto fail = [&](const std::string& problem) {
    out.error = problem;
    return out;
  };
  UavSite site;
  site.mothership = vehicle;
  site.mothership_id = runtime::stableId(vehicle);
  const scenario::Vehicle* self = nullptr;
  for (const auto& v : scenario.vehicles)
    if (v.id == vehicle) self = &v;
  if (self == nullptr) return fail("no vehicle \"" + vehicle + "\" in the scenario");
  if (self->cameras.empty()) return fail("vehicle " + vehicle + " has no camera");
  site.camera_name = self->cameras.front().id;
  site.camera_id = runtime::stableId(site.camera_name);
  site.camera = self->cameras.front().intrinsics;
  site.T_V_C = self->cameras.front().T_V_C;
  if (goal != nullptr) {
    const auto& A = site.camera;
    const auto& B = goal->camera;
    if (std::abs(A.fx - B.fx) > 1e-6 * A.fx || std::abs(A.fy - B.fy) > 1e-6 * A.fy ||
        std::abs(A.cx - B.cx) > 1e-6 * A.fx || std::abs(A.cy - B.cy) > 1e-6 * A.fy)
      return fail("the goal image was taken with other intrinsics than camera " + site.camera_name +
                  "'s (the UAV paper's relations take one A for I and I_R)");
  }

  const scenario::Target* reference = nullptr;
  for (const auto& t : scenario.targets)
    if (t.surveyed && !t.mounted() && t.family == scenario::TargetFamily::kAprilTag36h11 &&
        (goal == nullptr || goal->target_ids.count(targetId(t)))) {
      reference = &t;
      break;
    }
  if (reference == nullptr)
    return fail(goal == nullptr
                    ? "no surveyed fixed AprilTag in the scenario (the reference object)"
                    : "no surveyed AprilTag of the scenario is in the goal image (the reference object)");
  site.reference_name = reference->id;
  site.reference_id = targetId(*reference);
  site.T_G_Fstar = reference->T_G_T;
  site.target_width_m = reference->width_m;
  site.target_height_m = reference->height_m;

  for (const auto& t : scenario.targets) {
    if (!t.mounted() || t.mounted_on == vehicle) continue;
    if (t.family != scenario::TargetFamily::kAprilTag36h11)
      return fail("target " + t.id + " on " + t.mounted_on + ": a drone carries an AprilTag");
    if (std::abs(t.width_m - site.target_width_m) > 1e-9 ||
        std::abs(t.height_m - site.target_height_m) > 1e-9)
      return fail("target " + t.id + " on " + t.mounted_on + " differs in size from the reference object " +
                  reference->id + " (the UAV paper takes the same shape for both)");
    if (goal != nullptr && !goal->target_ids.count(targetId(t)))
      return fail("target " + t.id + " of drone " + t.mounted_on +
                  " is not in the goal image: no desired pose");
    site.drones.push_back({t.mounted_on, runtime::stableId(t.mounted_on), targetId(t), t.T_V_T});
  }
  if (site.drones.empty()) return fail("no drone: no other vehicle carries a target");
  out.site = std::move(site);
  return out;
}

Eigen::Matrix3d paperFrameFlip() {
  return Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
}

}  // namespace daisy::localization
