#pragma once
/// Daisy chaining (greenhouse paper, seeds/000 section 3, case IV, done as an estimate): at an instant
/// with a vehicle pose, every seen target that is not surveyed gets one pose observation for the map
/// (mapping::TargetMap: fusion over observations, promotion to calibrated by PromotionRule, chain depth).
///
/// The vehicle pose for a target rests only on localizing targets of smaller chain depth than the
/// target's own (re-estimated on that subset when needed), so a calibrated target is never observed from a
/// pose that rests on itself. The observation comes from the estimator that produced the vehicle pose:
/// - rig: T_G_T by 6-DOF least squares over the target's corners in every camera that sees it, the
///   cameras at T_G_V T_V_C (rigTargetPose);
/// - seed: case IV, T_G_F = T_G_V T_V_C T_C_F with T_C_F, the motion (eq. (40)) that carries F into the
///   camera, by one of two methods (CaseIVMethod):
///   - kPlaneHomography (the services'): from G_plane, F's own plane homography in the camera (the
///     homography service computes it), T_C_F = poseFromPlaneHomography(K⁻¹ G_plane) refined on the
///     corners (geometry::estimatePlanePose; planeHomographyTargetPose);
///   - kVirtualPoints (the paper's, eqs. (39)-(46)): the virtual coordinates in I_F of the points of π* (a
///     localizing target F*, through the vehicle pose), the homography G* from their pixels to F's, its free
///     decomposition (geometry::greenhouse::chainTargetFromVirtualPoints; caseIVTargetPose).
///   Both solve eq. (40) exactly from exact corners. With noisy corners the free decomposition re-estimates
///   π*'s normal, which the chain already knows, and is far worse: on the shipped aisle's rendered frames
///   its chained targets were up to 9 cm off where the plane homography's stay within 5 mm
///   (tests/unit/services/fusion/fusion_accuracy_test.cpp), so the services use kPlaneHomography and the
///   paper's experiment kVirtualPoints.
/// Either way its covariance is the pixel part plus the vehicle pose's, propagated (composeJacobian),
/// the latter marked as the part shared with other observations from the same chain.

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "localization/reference_view.hpp"
#include "localization/vehicle_estimate.hpp"
#include "mapping/target_map.hpp"

namespace daisy::localization {

/// daisy's two vehicle estimators.
enum class Estimator { kRig, kSeed };
/// "rig", "seed".
const char* toString(Estimator estimator);

/// Why a target got no observation at an instant ("chain.<toString>").
enum class ChainEvent {
  kPlanePoseFailed,      ///< no start for the target's pose (rig) or no plane pose for its covariance
  kTargetPoseFailed,     ///< the target's least squares failed or fit worse than max_target_rms_px
  kNoHomography,         ///< case IV: no homography of the target arrived
  kNoPlaneHomography,    ///< case IV: its homography has no G_plane
  kVirtualPointsBehind,  ///< case IV: π*'s virtual points are not in front of the forward camera
  kCaseIVFailed,         ///< case IV: G* or its decomposition failed
  /// The target's other planar-pose solution (mirrored about the line of sight, refined) fits its
  /// corners within χ²₆ 99.9% of the chosen one: the instant cannot tell which it is, so it is not fused.
  kAmbiguous,
};
const char* toString(ChainEvent event);

/// A target's pose from one instant, before the vehicle pose's uncertainty is added.
struct TargetPose {
  std::optional<Pose> T_G_T;
  Matrix6 pixel_covariance = Matrix6::Zero();  ///< from the corners' noise, over (δt, δθ) in G
  std::optional<ChainEvent> failure;
};

/// Rig method: T_G_T from every view `views` of one target (corners `corners_T`) by cameras at
/// T_G_V T_V_C, started at `initial` or else at the first view's plane pose.
TargetPose rigTargetPose(const std::vector<const Sighting*>& views,
                         const std::array<Eigen::Vector3d, 4>& corners_T, const Pose& T_G_V,
                         const std::optional<Pose>& initial, double max_rms_px);

/// Case IV from F's plane homography: T_G_F = T_G_V T_V_C T_C_F with T_C_F the closed form of
/// K⁻¹ G_plane refined on F's corners, and that refined pose's covariance. `view_F.homography` must carry
/// G_plane.
TargetPose planeHomographyTargetPose(const Sighting& view_F, const Pose& T_G_V);

/// Case IV: target F seen in `view_F` (the forward camera) from a vehicle at T_G_V, chained from F* at
/// T_G_Fstar whose reference view is `reference_Fstar` (its points m̄*_i in Cref and T_Fstar_Cref). F is
/// taken to have F*'s shape, as the paper does; for a target of another size pass F's corners placed at
/// F*'s reference view (canonicalReferenceView of F's corners).
TargetPose caseIVTargetPose(const Sighting& view_F, const Pose& T_G_V, const Pose& T_G_Fstar,
                            const ReferenceView& reference_Fstar);

/// The map's observation: T_G_T with covariance pixel part + J Σ_V Jᵀ (J = composeJacobian(T_G_V, T_G_T)),
/// the latter as the common part.
mapping::TargetObservation targetObservation(const Pose& T_G_T, const Matrix6& pixel_covariance,
                                             const VehicleEstimate& vehicle, int localizer_depth,
                                             std::int64_t stamp_ns);

/// How the seed method chains (case IV).
enum class CaseIVMethod { kPlaneHomography, kVirtualPoints };

struct ChainOptions {
  Estimator estimator = Estimator::kRig;
  CaseIVMethod case_iv = CaseIVMethod::kPlaneHomography;
  double max_target_rms_px = 2.0;
  /// d* of the reference views (case IV).
  double reference_distance_m = 2.0;
};

struct ChainResult {
  /// Targets whose map entry changed.
  std::vector<std::uint64_t> changed_targets;
  /// What the map did with each observation offered (kFused: it changed).
  std::vector<mapping::ObserveResult> outcomes;
  std::vector<ChainEvent> events;
};

/// The vehicle estimate from a subset of the localizing sightings (the estimator's own), or nullopt.
using SubsetEstimator = std::function<std::optional<VehicleEstimate>(const std::vector<const Sighting*>&)>;

/// Chains every target of `sightings` into `map` from the vehicle estimate `primary`, which rests on
/// `localizing` (the sightings with a localizer, in order); `reestimate` gives the pose on a subset.
ChainResult chainTargets(mapping::TargetMap& map, const std::vector<Sighting>& sightings,
                         const std::vector<const Sighting*>& localizing, const VehicleEstimate& primary,
                         const SubsetEstimator& reestimate, std::int64_t stamp_ns,
                         const ChainOptions& options);

}  // namespace daisy::localization
