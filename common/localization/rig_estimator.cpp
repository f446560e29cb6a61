#include "localization/rig_estimator.hpp"

#include <algorithm>

#include "geometry/plane_pose.hpp"
#include "geometry/pose_estimation.hpp"
#include "geometry/target_corners.hpp"

namespace daisy::localization {
namespace {

std::optional<Pose> planeStart(const std::vector<const Sighting*>& views) {
  for (const Sighting* v : views) {
    const auto plane =
        geometry::estimatePlanePose(geometry::planeCorners(v->corners_T), pixelsOf(v->view), v->camera->K);
    if (!plane.ok()) continue;
    return v->localizer->T_G_T * plane.T_C_T.inverse() * v->camera->T_V_C.inverse();
  }
  return std::nullopt;
}

}  // namespace

std::optional<VehicleEstimate> rigEstimate(const std::vector<const Sighting*>& views,
                                           const std::optional<Pose>& start,
                                           const RigEstimatorOptions& options) {
  if (views.empty()) return std::nullopt;
  const auto model = options.planar ? geometry::PoseModel::kPlanar3Dof : geometry::PoseModel::kFull6Dof;
  auto solveFrom = [&](const Pose& initial_any) -> std::optional<geometry::PoseEstimate> {
    const Pose initial = options.planar ? geometry::planarPose(initial_any, 0.0) : initial_any;
    std::vector<geometry::PoseObservation> observations;
    observations.reserve(4 * views.size());
    for (const Sighting* v : views) {
      const Pose T_C_G = (initial * v->camera->T_V_C).inverse();
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d& s = v->corners_T[static_cast<std::size_t>(k)];
        geometry::PoseObservation o;
        o.K = v->camera->K;
        o.T_camera = v->camera->T_V_C;
        o.point = v->localizer->T_G_T * s;
        o.pixel_px = v->view.corners_px[k];
        o.covariance_px =
            v->view.covariances_px2[k] +
            targetPixelCovariance(v->localizer->covariance, v->localizer->T_G_T, s, T_C_G, v->camera->K);
        observations.push_back(o);
      }
    }
    auto estimate = geometry::estimateBodyPose(observations, initial, model);
    if (!estimate.ok() || estimate.rms_px > options.max_rms_px) return std::nullopt;
    return estimate;
  };
  std::optional<geometry::PoseEstimate> estimate;
  if (start) estimate = solveFrom(*start);
  if (!estimate) {
    if (const auto plane = planeStart(views)) estimate = solveFrom(*plane);
  }
  if (!estimate) return std::nullopt;
  VehicleEstimate out;
  out.T_G_V = estimate->T_G_B;
  out.covariance = symmetric(estimate->covariance);
  out.rms_px = estimate->rms_px;
  for (const Sighting* v : views) {
    out.sources.push_back({v->view.target_id, v->camera->camera_id, 0});
    out.depth = std::max(out.depth, v->localizer->depth);
  }
  return out;
}

}  // namespace daisy::localization
