#pragma once
/// The site as every service sees it: its targets (identity, size, corners and, only for surveyed ones,
/// the pose), its vehicles and their cameras. Read from a scenario file; the simulator's truth of
/// targets that are not surveyed never leaves this file.
///
/// The one id rule: a target's id is runtime::targetKey(family name, code), the code being the tag's
/// code for AprilTags and the colour's index for the greenhouse paper's rectangles, so a detector
/// (which reads family and code off the image) and the site agree without a lookup.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "geometry/camera.hpp"
#include "localization/camera_intake.hpp"
#include "mapping/target_map.hpp"
#include "scenario/scenario.hpp"

namespace daisy::localization {

using geometry::Pose;

/// "apriltag36h11" or "colour": the family's name on the wire and in map files.
const char* familyName(scenario::TargetFamily family);
/// The family of a name; nullopt for anything else.
std::optional<scenario::TargetFamily> familyFromName(const std::string& name);
/// The id of a target of `family` with `code` (tag code or colour index).
std::uint64_t targetId(scenario::TargetFamily family, std::uint32_t code);
/// The code of a scenario target: its tag code, or its colour's index.
std::uint32_t targetCode(const scenario::Target& target);
/// targetId(target.family, targetCode(target)).
std::uint64_t targetId(const scenario::Target& target);

/// A target of the site: what any service may know of it.
struct SiteTarget {
  mapping::TargetInfo info;
  /// Corners s_i in the target frame (DESIGN.md order), z = 0.
  std::array<Eigen::Vector3d, 4> corners_T{};
  /// T_G_T when the site says the target is surveyed; never set for the others (simulator truth).
  std::optional<Pose> surveyed_T_G_T;
};

/// The site's targets, in the scenario's order. Never copies the pose of a target that is not surveyed.
std::vector<SiteTarget> siteTargets(const scenario::Scenario& site);

/// A vehicle of the site.
struct SiteVehicle {
  std::string name;
  std::uint64_t vehicle_id = 0;  ///< runtime::stableId(name)
  /// Air vehicles are estimated with 6 degrees of freedom, ground ones with 3 (x, y, yaw).
  bool air = false;
};

/// The vehicle `name` of `site`; nullopt when there is none.
std::optional<SiteVehicle> siteVehicle(const scenario::Scenario& site, const std::string& name);

/// The calibration of every camera of vehicle `vehicle_name` (as its camera service publishes it, so a
/// service started with the site works before the live CameraInfo arrives); empty for no such vehicle.
std::vector<CameraCalibration> siteCameras(const scenario::Scenario& site, const std::string& vehicle_name);

/// The vehicle carrying camera `camera_name` in `site`; empty when no vehicle has it.
std::string vehicleOfCamera(const scenario::Scenario& site, const std::string& camera_name);

}  // namespace daisy::localization
