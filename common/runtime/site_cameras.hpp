#pragma once
/// The CameraInfo a camera service publishes, built from a site (scenario) file: services that are given
/// --scenario start with it, so a restarted service works before discovery brings the live CameraInfo
/// (which then replaces it).

#include <string>
#include <vector>

#include "geometry/camera.hpp"
#include "scenario/scenario.hpp"
#include "transport/messages.hpp"

namespace daisy::runtime {

/// The CameraInfo of one camera: intrinsics, distortion, size, T_V_C (runtime::toMessage), names and ids.
msg::CameraInfo cameraInfoOf(std::uint64_t camera_id, std::uint64_t vehicle_id, const std::string& camera_name,
                             const geometry::CameraModel& model, const geometry::Pose& T_V_C, std::int64_t stamp_ns);

/// CameraInfo of each camera of vehicle `vehicle_name` in `site` (intrinsics, T_V_C, names and ids as the
/// camera service publishes them); empty when the site has no such vehicle.
std::vector<msg::CameraInfo> siteCameras(const scenario::Scenario& site, const std::string& vehicle_name);

/// The vehicle carrying camera `camera_name` in `site`; empty when no vehicle has it.
std::string vehicleOfCamera(const scenario::Scenario& site, const std::string& camera_name);

}  // namespace daisy::runtime
