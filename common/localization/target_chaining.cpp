#include "localization/target_chaining.hpp"

#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "geometry/greenhouse_cases.hpp"
#include "geometry/plane_pose.hpp"
#include "geometry/pose_estimation.hpp"
#include "geometry/rotation.hpp"
#include "geometry/target_corners.hpp"
#include "localization/gated_mean.hpp"

namespace daisy::localization {
namespace {

/// F's plane pose from its corners and their noise (refined, with its covariance in the camera).
geometry::PlanePoseResult planePoseOf(const Sighting& view_F) {
  return geometry::estimatePlanePose(geometry::planeCorners(view_F.corners_T), pixelsOf(view_F.view),
                                     view_F.camera->K, meanCornerSigma(view_F.view));
}

/// A plane pose's covariance (left perturbation in the camera at T_G_C) in G.
Matrix6 planeCovarianceInG(const geometry::PlanePoseResult& plane, const Pose& T_G_C) {
  const Matrix6 J = cameraToWorldJacobian(T_G_C);
  return symmetric(J * plane.covariance * J.transpose());
}

/// Σ rᵀ Σ_px⁻¹ r over the corners of a target problem at T_G_T (infinite when a corner is behind a camera).
double reprojectionChi2(const std::vector<geometry::PoseObservation>& observations, const Pose& T_G_T) {
  double chi2 = 0;
  for (const auto& o : observations) {
    const Eigen::Vector3d p_C = o.T_camera.inverse() * (T_G_T * o.point);
    if (!(p_C.z() > 0)) return std::numeric_limits<double>::infinity();
    const Eigen::Vector2d r = (o.K * p_C).hnormalized() - o.pixel_px;
    chi2 += r.dot(o.covariance_px.ldlt().solve(r));
  }
  return chi2;
}

/// The better of `best` and the other planar-pose solution (started mirrored about the line of sight of
/// the first observation's camera); nullopt when the two fit the corners alike (ChainEvent::kAmbiguous).
std::optional<geometry::PoseEstimate> unambiguous(const std::vector<geometry::PoseObservation>& observations,
                                                 const geometry::PoseEstimate& best) {
  const Pose& T_G_C = observations.front().T_camera;
  const Pose start = T_G_C * geometry::mirroredPlanePose(T_G_C.inverse() * best.T_G_B);
  const auto other = geometry::estimateTargetPose(observations, start, geometry::PoseModel::kFull6Dof);
  if (!other.ok() || geometry::rotationAngle(other.T_G_B.linear() * best.T_G_B.linear().transpose()) < 1e-3)
    return best;  // no second solution
  const double chi2_best = reprojectionChi2(observations, best.T_G_B);
  const double chi2_other = reprojectionChi2(observations, other.T_G_B);
  if (std::abs(chi2_other - chi2_best) < kChi2Gate6Dof) return std::nullopt;
  return chi2_other < chi2_best ? other : best;
}

}  // namespace

const char* toString(Estimator estimator) { return estimator == Estimator::kRig ? "rig" : "seed"; }

const char* toString(ChainEvent event) {
  switch (event) {
    case ChainEvent::kPlanePoseFailed:
      return "plane_pose_failed";
    case ChainEvent::kTargetPoseFailed:
      return "target_pose_failed";
    case ChainEvent::kNoHomography:
      return "no_homography";
    case ChainEvent::kNoPlaneHomography:
      return "no_plane_homography";
    case ChainEvent::kVirtualPointsBehind:
      return "virtual_points_behind";
    case ChainEvent::kCaseIVFailed:
      return "case_iv_failed";
    case ChainEvent::kAmbiguous:
      return "ambiguous";
  }
  return "unknown";
}

TargetPose rigTargetPose(const std::vector<const Sighting*>& views,
                         const std::array<Eigen::Vector3d, 4>& corners_T, const Pose& T_G_V,
                         const std::optional<Pose>& initial_pose, double max_rms_px) {
  TargetPose out;
  std::optional<Pose> initial = initial_pose;
  std::vector<geometry::PoseObservation> observations;
  for (const Sighting* v : views) {
    const Pose T_G_C = T_G_V * v->camera->T_V_C;
    if (!initial) {
      const auto plane =
          geometry::estimatePlanePose(geometry::planeCorners(corners_T), pixelsOf(v->view), v->camera->K);
      if (plane.ok()) initial = T_G_C * plane.T_C_T;
    }
    for (int k = 0; k < 4; ++k) {
      geometry::PoseObservation o;
      o.K = v->camera->K;
      o.T_camera = T_G_C;
      o.point = corners_T[static_cast<std::size_t>(k)];
      o.pixel_px = v->view.corners_px[k];
      o.covariance_px = v->view.covariances_px2[k];
      observations.push_back(o);
    }
  }
  if (!initial) {
    out.failure = ChainEvent::kPlanePoseFailed;
    return out;
  }
  const auto fitted = geometry::estimateTargetPose(observations, *initial, geometry::PoseModel::kFull6Dof);
  if (!fitted.ok()) {
    out.failure = ChainEvent::kTargetPoseFailed;
    return out;
  }
  // Started at the map's estimate, the fit stays in its basin: the other solution is tried every time.
  const auto estimate = unambiguous(observations, fitted);
  if (!estimate) {
    out.failure = ChainEvent::kAmbiguous;
    return out;
  }
  if (estimate->rms_px > max_rms_px) {
    out.failure = ChainEvent::kTargetPoseFailed;
    return out;
  }
  out.T_G_T = estimate->T_G_B;
  out.pixel_covariance = estimate->covariance;
  return out;
}

TargetPose planeHomographyTargetPose(const Sighting& view_F, const Pose& T_G_V) {
  TargetPose out;
  const RigCamera& camera = *view_F.camera;
  const Pose T_G_C = T_G_V * camera.T_V_C;
  // geometry::estimatePlanePose: the closed form of the corners' plane homography (G_plane's, Zhang 2000)
  // refined on their reprojection error, the pose whose covariance the observation carries. The closed
  // form alone is less accurate than that covariance says.
  const geometry::PlanePoseResult plane = planePoseOf(view_F);
  if (!plane.ok() || !plane.T_C_T.matrix().allFinite()) {
    out.failure = ChainEvent::kPlanePoseFailed;
    return out;
  }
  out.T_G_T = T_G_C * plane.T_C_T;
  out.pixel_covariance = planeCovarianceInG(plane, T_G_C);
  return out;
}

TargetPose caseIVTargetPose(const Sighting& view_F, const Pose& T_G_V, const Pose& T_G_Fstar,
                            const ReferenceView& reference_Fstar) {
  TargetPose out;
  const RigCamera& camera = *view_F.camera;
  const Pose T_G_Fcam = T_G_V * camera.T_V_C;
  // Eq. (39): π*'s points in I_F, through the vehicle pose: m̄*'_i = T_Fcam_Cref m̄*_i.
  const Pose T_Fcam_Fstar = T_G_Fcam.inverse() * T_G_Fstar;
  const Pose T_Fcam_Cref = T_Fcam_Fstar * reference_Fstar.T_T_Cref;
  geometry::Points3 m_virtual;
  for (const auto& m : reference_Fstar.m_ref) {
    m_virtual.push_back(T_Fcam_Cref * m);
    if (!(m_virtual.back().z() > 0)) {
      out.failure = ChainEvent::kVirtualPointsBehind;
      return out;
    }
  }
  const auto chained = geometry::greenhouse::chainTargetFromVirtualPoints(
      m_virtual, pixelsOf(view_F.view), camera.K, T_G_Fstar, T_Fcam_Fstar);  // eqs. (40)-(46)
  if (!chained.ok() || !chained.T_G_F.matrix().allFinite()) {
    out.failure = ChainEvent::kCaseIVFailed;
    return out;
  }
  // The pixel part of its covariance: that of F's plane pose from the same corners.
  const geometry::PlanePoseResult plane = planePoseOf(view_F);
  if (!plane.ok()) {
    out.failure = ChainEvent::kPlanePoseFailed;
    return out;
  }
  out.T_G_T = chained.T_G_F;
  out.pixel_covariance = planeCovarianceInG(plane, T_G_Fcam);
  return out;
}

mapping::TargetObservation targetObservation(const Pose& T_G_T, const Matrix6& pixel_covariance,
                                             const VehicleEstimate& vehicle, int localizer_depth,
                                             std::int64_t stamp_ns) {
  mapping::TargetObservation observation;
  observation.T_G_T = T_G_T;
  observation.stamp_ns = stamp_ns;
  observation.localizer_depth = localizer_depth;
  const Matrix6 J = composeJacobian(vehicle.T_G_V, T_G_T);
  const Matrix6 vehicle_part = symmetric(J * vehicle.covariance * J.transpose());
  // The pixel part is common too: a target's corner errors repeat from frame to frame (the detector's
  // bias for that view, not the image noise, dominates them), so they do not average down over the
  // observations. Taken as independent, the chained targets of the generated aisles (seeds 1-10) had a
  // mean NEES of 16.5 over six axes (median over seeds; seed 4: 463, z off by 22σ); taken as common, 0.41
  // (worst 6.7), and the vehicle poses resting on them 0.83 instead of 2.3 (worst 8.7 instead of 102).
  observation.common_covariance = vehicle_part + symmetric(pixel_covariance);
  observation.covariance = symmetric(pixel_covariance) + vehicle_part;
  return observation;
}

ChainResult chainTargets(mapping::TargetMap& map, const std::vector<Sighting>& sightings,
                         const std::vector<const Sighting*>& localizing, const VehicleEstimate& primary,
                         const SubsetEstimator& reestimate, std::int64_t stamp_ns,
                         const ChainOptions& options) {
  ChainResult result;
  std::set<std::uint64_t> targets;
  for (const auto& s : sightings) targets.insert(s.view.target_id);
  std::map<std::vector<const Sighting*>, std::optional<VehicleEstimate>> subset_poses;
  for (const std::uint64_t target_id : targets) {
    const mapping::MapEntry* entry = map.find(target_id);
    if (!entry || entry->status == mapping::TargetStatus::kSurveyed) continue;
    // The vehicle pose from localizing targets other than this one and shallower than it.
    std::vector<const Sighting*> subset;
    int depth = 0;
    for (const Sighting* s : localizing) {
      if (s->view.target_id == target_id || s->localizer->depth >= entry->depth) continue;
      subset.push_back(s);
      depth = std::max(depth, s->localizer->depth);
    }
    if (subset.empty() || !map.accepts(target_id, depth)) continue;
    const VehicleEstimate* vehicle = &primary;
    if (subset != localizing) {
      auto it = subset_poses.find(subset);
      if (it == subset_poses.end()) it = subset_poses.emplace(subset, reestimate(subset)).first;
      if (!it->second) continue;
      vehicle = &*it->second;
    }

    std::vector<const Sighting*> views;
    for (const auto& s : sightings)
      if (s.view.target_id == target_id) views.push_back(&s);
    TargetPose pose;
    if (options.estimator == Estimator::kRig) {
      std::optional<Pose> initial;
      if (entry->observation_count > 0) initial = entry->T_G_T;
      pose =
          rigTargetPose(views, views.front()->corners_T, vehicle->T_G_V, initial, options.max_target_rms_px);
    } else {
      // Case IV through the last view of the target whose homography has G_plane (the one with a plane
      // pose), chained from the shallowest localizing target of the subset.
      const Sighting* view = nullptr;
      for (const Sighting* candidate : views)
        if (candidate->homography) view = candidate;
      if (!view) {
        result.events.push_back(ChainEvent::kNoHomography);
        continue;
      }
      if (!view->homography->G_plane) {
        result.events.push_back(ChainEvent::kNoPlaneHomography);
        continue;
      }
      if (options.case_iv == CaseIVMethod::kPlaneHomography) {
        pose = planeHomographyTargetPose(*view, vehicle->T_G_V);
      } else {
        const Sighting* anchor = subset.front();
        for (const Sighting* s : subset)
          if (s->localizer->depth < anchor->localizer->depth) anchor = s;
        // F's corners at F*'s reference view; the paper's own photograph of F* where there is one (F then
        // has F*'s shape, as the paper takes it).
        const ReferenceView reference =
            anchor->reference
                ? *anchor->reference
                : canonicalReferenceView(view->corners_T, view->camera->K, options.reference_distance_m);
        pose = caseIVTargetPose(*view, vehicle->T_G_V, anchor->localizer->T_G_T, reference);
      }
    }
    if (!pose.T_G_T) {
      result.events.push_back(*pose.failure);
      continue;
    }
    const auto outcome = map.observe(
        target_id, targetObservation(*pose.T_G_T, pose.pixel_covariance, *vehicle, depth, stamp_ns));
    result.outcomes.push_back(outcome);
    if (outcome == mapping::ObserveResult::kFused) result.changed_targets.push_back(target_id);
  }
  return result;
}

}  // namespace daisy::localization
