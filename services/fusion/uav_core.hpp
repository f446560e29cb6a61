#pragma once
/// The mothership's fusion (the UAV paper, seeds/001): per drone and image of the mothership's camera, from
/// the homography service's G, G_rd, G_r and their known-normal decompositions (daisy/uav/homography), the
/// regulation errors e_v, e_ω of the drone against its desired pose, expressed in the a-priori view I_R
/// (eqs. (11), (25)-(41), geometry::uav::regulationErrorFromHomographies), with their covariance from the
/// corners' pixel noise, and the poses in G of the drone and of the mothership from the surveyed
/// reference object. No DDS.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "geometry/camera.hpp"
#include "localization/uav_error.hpp"
#include "localization/uav_homography.hpp"
#include "localization/uav_site.hpp"
#include "localization/vehicle_estimate.hpp"

namespace daisy::services::fusion {

using localization::UavSite;

struct UavOptions {
  /// A drone whose e_v or e_ω has a standard deviation above this (any component) is ambiguous.
  double max_sigma = 0.05;
  /// Covariance of (e_v, e_ω) by numeric differentiation over every corner (current and goal).
  bool covariance = true;
  /// The paper's level drones (π parallel to π*) imposed on the rotations too (regulationErrorFromImages).
  bool level = true;
};

/// A pose in G of a drone or of the mothership.
struct UavPose {
  std::uint64_t vehicle_id = 0;
  std::int64_t stamp_ns = 0;
  localization::VehicleEstimate estimate;
};

/// What one drone's homographies give: its error (tracked, lost or ambiguous), the pose in G of the
/// tracked drone and, once per image, of the mothership.
struct UavOutcome {
  std::vector<localization::UavErrorEstimate> errors;
  std::vector<UavPose> poses;
};

class UavCore {
 public:
  explicit UavCore(UavSite site, UavOptions options = {});

  /// One drone's homographies (others' cameras or drones: empty outcome). The mothership's pose goes out
  /// with the first sample of each image.
  UavOutcome onHomography(const localization::UavHomographySample& homography);

  const UavSite& site() const { return site_; }
  std::uint64_t sourceId() const { return source_id_; }

 private:
  UavSite site_;
  UavOptions options_;
  std::uint64_t source_id_ = 0;
  std::int64_t mothership_stamp_ns_ = 0;  ///< the image whose mothership pose went out last
};

}  // namespace daisy::services::fusion
