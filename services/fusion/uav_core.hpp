#pragma once
/// The mothership's fusion (the UAV paper, seeds/001): per drone and image of the mothership's camera, from
/// the homography service's G, G_rd, G_r and their known-normal decompositions (daisy/uav/homography), the
/// regulation errors e_v, e_ω of the drone against its desired pose, expressed in the a-priori view I_R
/// (eqs. (11), (25)-(41), geometry::uav::regulationErrorFromHomographies), with their covariance from the
/// corners' pixel noise, and the poses in G of the drone and of the mothership from the surveyed
/// reference object (the mothership's through its track, the drones' hanging on it). No DDS.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "geometry/camera.hpp"
#include "localization/pose_track.hpp"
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
  /// The mothership's track. Its pose from one view of the reference object is noisy (a 50 px tag at
  /// 7 m leaves its tilt good to about 1°, which is 13 cm at the camera) and two-fold ambiguous; the two
  /// planar-pose solutions are weighed by their fit and by the track's prediction into one fix, the track
  /// gates it, and what goes out is the filter's estimate. A mothership hovers or flies smoothly:
  /// accelerations of σ 0.5 m/s², 0.5 rad/s².
  localization::TrackOptions mothership_track = [] {
    localization::TrackOptions o;
    o.planar = false;
    o.acceleration_sigma_mps2 = 0.5;
    o.angular_acceleration_sigma_radps2 = 0.5;
    return o;
  }();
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
  /// Heartbeat counters to add 1 to, once per image: "mothership.<track decision>" and
  /// "mothership.ambiguous" (neither the corners nor the track tell the reference object's two planar-pose
  /// solutions apart: the fix spans both).
  std::vector<std::string> counters;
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
  /// The mothership's camera in G at image `h`: the track's estimate after it took this image's view of
  /// the reference object (nullopt: not seen, or an outlier). Estimated with the image's first
  /// sample, which also carries the mothership's pose out.
  const std::optional<localization::VehicleEstimate>& cameraAt(const localization::UavHomographySample& h,
                                                               UavOutcome& out);

  UavSite site_;
  UavOptions options_;
  std::uint64_t source_id_ = 0;
  localization::PoseTrack mothership_track_;
  std::int64_t camera_stamp_ns_ = 0;                     ///< the image cameraAt estimated last
  std::optional<localization::VehicleEstimate> camera_;  ///< T_G_C and its covariance at that image
};

}  // namespace daisy::services::fusion
