#pragma once
/// The greenhouse paper's seed method (seeds/000 section 3, cases II and III), per instant: every
/// localizing target with a homography gives T_G_V through its chosen decomposition candidate,
/// T_G_V = T_G_T T_T_Cref T_Ccur_Cref⁻¹ T_V_C⁻¹ (eqs. (28)-(29) forward camera, (37)-(38) reverse,
/// reference_view.hpp), with a covariance from its corners' noise (first order, through the same
/// homography and decomposition, geometry::greenhouse::cameraMotionFromReference) plus the target's own
/// (composeJacobian); several targets are combined by gatedMean. A ground vehicle's pose is projected on
/// the plane of motion (z = 0, level) and its covariance kept to x, y, yaw.

#include <optional>
#include <vector>

#include "localization/reference_view.hpp"
#include "localization/vehicle_estimate.hpp"

namespace daisy::localization {

/// What the seed method met, for the heartbeat ("seed.<toString>").
enum class SeedEvent {
  kNoCandidate,       ///< a view's homography had no usable candidate
  kCovarianceFailed,  ///< the covariance could not be propagated (a view left out)
  kOutlierDropped,    ///< the gate dropped a view
};
const char* toString(SeedEvent event);

/// Index of the candidate the seed method follows: the homography service's chosen one; when it chose
/// none, the visible one whose normal is closest to π*'s known normal (0, 0, 1) in Cref. -1 for none.
int seedCandidate(const TargetHomography& homography);

/// T_G_V with covariance from one view, through candidate `candidate` of its homography against
/// `reference` (the view's reference view). nullopt when the motion is not finite or the covariance
/// cannot be propagated (`event` then says which).
std::optional<VehicleEstimate> seedViewEstimate(const Sighting& view, const ReferenceView& reference,
                                                int candidate, bool planar, SeedEvent* event = nullptr);

struct SeedResult {
  std::optional<VehicleEstimate> estimate;
  std::vector<SeedEvent> events;
};

/// The seed estimate from every view that has a homography (against the view's reference view: the
/// canonical one at the homography's d*, `default_distance_m` when it carries none, unless it has its own).
SeedResult seedEstimate(const std::vector<const Sighting*>& views, bool planar, double default_distance_m);

}  // namespace daisy::localization
