#pragma once
/// Helpers of the fusion tests: what a camera and a feature service would publish for a scenario, as the
/// fusion node hands it to the core, and map records as they travel between vehicles.

#include <optional>
#include <string>

#include "fusion/fusion_core.hpp"
#include "localization/site.hpp"
#include "runtime/ids.hpp"
#include "runtime/localization_messages.hpp"
#include "scenario/loader.hpp"
#include "scenario/scenario.hpp"
#include "scenario/truth.hpp"
#include "transport/messages.hpp"

namespace daisy::services::fusion::testing {

inline std::string scenarioPath(const std::string& name) { return std::string(DAISY_SOURCE_DIR) + "/deploy/scenarios/" + name; }

inline scenario::Scenario loadOrDie(const std::string& name) {
  const auto loaded = scenario::loadScenario(scenarioPath(name));
  if (!loaded.ok()) throw std::runtime_error(loaded.message());
  return *loaded.scenario;
}

inline localization::CameraCalibration cameraInfo(const scenario::Vehicle& vehicle, const scenario::Camera& camera) {
  return localization::calibrationOf(runtime::stableId(camera.id), runtime::stableId(vehicle.id), camera.id,
                                     camera.intrinsics, camera.T_V_C);
}

inline std::uint64_t targetIdOf(const scenario::Target& t) { return localization::targetId(t); }

/// `core`'s estimate of `target_id` as daisy/map/targets carries it, or nullopt when it has none.
inline std::optional<msg::TargetEstimate> publishedEstimate(const FusionCore& core, std::uint64_t target_id,
                                                           std::int64_t fallback_stamp_ns) {
  const mapping::MapEntry* entry = core.map().find(target_id);
  if (!entry || entry->status == mapping::TargetStatus::kUnknown) return std::nullopt;
  return runtime::toMessage(*entry, core.options().source_id, fallback_stamp_ns);
}

/// The exact projections of every target fully inside the image (no distortion in
/// the scenarios used), each corner with covariance sigma² I.
inline msg::FrameFeatures exactFeatureMessage(const scenario::Scenario& site, const scenario::Vehicle& vehicle,
                                        const scenario::Camera& camera, double t_s, std::int64_t stamp_ns,
                                        double sigma_px = 0.05) {
  msg::FrameFeatures f;
  f.camera_id = runtime::stableId(camera.id);
  f.vehicle_id = runtime::stableId(vehicle.id);
  f.stamp_ns = stamp_ns;
  const Pose T_G_C = scenario::cameraPoseAt(vehicle, camera, t_s);
  for (std::size_t i = 0; i < site.targets.size(); ++i) {
    const auto seen = scenario::projectTarget(camera.intrinsics, T_G_C, site.targets[i], i);
    if (!seen.in_front || !seen.facing || !seen.inside_image) continue;
    msg::TargetObservation o;
    o.target_id = targetIdOf(site.targets[i]);
    o.code = static_cast<std::uint32_t>(site.targets[i].code);
    o.family = "apriltag36h11";
    for (int k = 0; k < 4; ++k) {
      o.corners_px[2 * k] = seen.corners_px[k].x();
      o.corners_px[2 * k + 1] = seen.corners_px[k].y();
      o.corner_covariance_px2[4 * k] = sigma_px * sigma_px;
      o.corner_covariance_px2[4 * k + 3] = sigma_px * sigma_px;
    }
    f.targets.push_back(o);
  }
  return f;
}

/// The same as the fusion node hands it to the core.
inline localization::FrameObservations exactFeatures(const scenario::Scenario& site, const scenario::Vehicle& vehicle,
                                                     const scenario::Camera& camera, double t_s, std::int64_t stamp_ns,
                                                     double sigma_px = 0.05) {
  return runtime::toFrameObservations(exactFeatureMessage(site, vehicle, camera, t_s, stamp_ns, sigma_px));
}

}  // namespace daisy::services::fusion::testing
