#pragma once
/// daisy's rig estimator, where the paper stops: every corner of every localizing target seen by every
/// camera of the rig at one instant in one least-squares estimate of T_G_V (geometry::estimateBodyPose;
/// x, y, yaw for a ground vehicle, 6 DOF for an air one), weighted by each corner's pixel covariance plus
/// what its target's pose uncertainty adds to it (targetPixelCovariance, at the starting pose). Its
/// covariance is the sandwich of that weighted fit with the target's error shared by all of its corners
/// (sharedTargetCovariance in rig_estimator.cpp), not the fit's own inverse information.
/// Started from `start` (the previous pose, or the seed estimate), else from the plane pose of the first
/// view that gives one; an estimate with reprojection RMS above `max_rms_px` is refused.

#include <optional>
#include <vector>

#include "localization/vehicle_estimate.hpp"

namespace daisy::localization {

struct RigEstimatorOptions {
  bool planar = true;
  double max_rms_px = 2.0;
};

/// nullopt when no start converges within max_rms_px.
std::optional<VehicleEstimate> rigEstimate(const std::vector<const Sighting*>& views,
                                           const std::optional<Pose>& start,
                                           const RigEstimatorOptions& options);

}  // namespace daisy::localization
