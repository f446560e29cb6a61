#include "localization/seed_estimator.hpp"

#include <limits>

#include "geometry/covariance.hpp"
#include "geometry/greenhouse_cases.hpp"
#include "geometry/pose_estimation.hpp"
#include "geometry/rotation.hpp"
#include "localization/gated_mean.hpp"

namespace daisy::localization {
namespace {

const Eigen::Vector3d kReferenceNormal(0, 0, 1);  // π*'s normal in Cref: nᵀ m̄* = d* > 0

/// The seed relation for one view recomputed from pixels (for the covariance): T_G_V, or nullopt. The
/// solution followed is the positive-depth one whose R is closest to `R_chosen`.
std::optional<Pose> seedFromPixels(const ReferenceView& reference, const geometry::Points2& p_cur,
                                   const RigCamera& camera, const Pose& T_G_T,
                                   const Eigen::Matrix3d& R_chosen) {
  geometry::DecompositionOptions options;
  options.normal_prior = kReferenceNormal;
  const auto motion = geometry::greenhouse::cameraMotionFromReference(
      reference.p_ref_px, p_cur, reference.K, camera.K, reference.distance_m, options);
  if (!motion.homography.ok() || motion.decomposition.solutions.empty()) return std::nullopt;
  const geometry::HomographySolution* s = nullptr;
  double best = std::numeric_limits<double>::infinity();
  for (const auto& solution : motion.decomposition.solutions) {
    if (!solution.positive_depth) continue;
    const double distance = geometry::rotationAngle(solution.R * R_chosen.transpose());
    if (distance < best) {
      best = distance;
      s = &solution;
    }
  }
  if (!s) return std::nullopt;
  return vehicleFromReferenceMotion(T_G_T, reference.T_T_Cref, referenceMotion(s->R, s->t, reference.distance_m),
                                    camera.T_V_C);
}

}  // namespace

const char* toString(SeedEvent event) {
  switch (event) {
    case SeedEvent::kNoCandidate:
      return "no_candidate";
    case SeedEvent::kCovarianceFailed:
      return "covariance_failed";
    case SeedEvent::kOutlierDropped:
      return "outlier_dropped";
  }
  return "unknown";
}

int seedCandidate(const TargetHomography& h) {
  if (h.chosen_index >= 0 && static_cast<std::size_t>(h.chosen_index) < h.candidates.size())
    return h.chosen_index;
  int best = -1;
  double best_dot = -2;
  for (std::size_t i = 0; i < h.candidates.size(); ++i) {
    const auto& c = h.candidates[i];
    if (!c.visible) continue;
    const double dot = c.n.normalized().dot(kReferenceNormal);
    if (dot > best_dot) {
      best_dot = dot;
      best = static_cast<int>(i);
    }
  }
  return best;
}

std::optional<VehicleEstimate> seedViewEstimate(const Sighting& v, const ReferenceView& reference,
                                                int candidate, bool planar, SeedEvent* event) {
  const RigCamera& camera = *v.camera;
  const Pose& T_G_T = v.localizer->T_G_T;
  // Eq. (26) at the reference view's d* (a homography that carries none was given the default).
  const DecompositionCandidate& c = v.homography->candidates.at(static_cast<std::size_t>(candidate));
  const Pose T_Ccur_Cref = referenceMotion(c.R, c.x_h, reference.distance_m);
  if (!T_Ccur_Cref.matrix().allFinite()) {
    if (event) *event = SeedEvent::kNoCandidate;
    return std::nullopt;
  }
  Pose T_G_V = vehicleFromReferenceMotion(T_G_T, reference.T_T_Cref, T_Ccur_Cref, camera.T_V_C);
  if (planar) T_G_V = geometry::planarPose(T_G_V, 0.0);

  // Covariance: the corners' noise through homography and decomposition (first order), then the
  // target's own uncertainty.
  Eigen::VectorXd x(8);
  Eigen::MatrixXd input_covariance = Eigen::MatrixXd::Zero(8, 8);
  for (int k = 0; k < 4; ++k) {
    x.segment<2>(2 * k) = v.view.corners_px[k];
    input_covariance.block<2, 2>(2 * k, 2 * k) = v.view.covariances_px2[k];
  }
  const Eigen::Matrix3d R_chosen = T_Ccur_Cref.linear();
  bool failed = false;
  const auto f = [&](const Eigen::VectorXd& pixels) -> Eigen::VectorXd {
    geometry::Points2 p_cur;
    for (int k = 0; k < 4; ++k) p_cur.push_back(pixels.segment<2>(2 * k));
    auto T = seedFromPixels(reference, p_cur, camera, T_G_T, R_chosen);
    if (!T) {
      failed = true;
      return Eigen::VectorXd::Zero(6);
    }
    if (planar) T = geometry::planarPose(*T, 0.0);
    return mapping::poseDifference(*T, T_G_V);
  };
  Matrix6 covariance = geometry::propagateCovariance(f, x, input_covariance, 1e-4);
  if (failed || !covariance.allFinite()) {
    if (event) *event = SeedEvent::kCovarianceFailed;
    return std::nullopt;
  }
  const Matrix6 J = composeJacobian(T_G_T, T_G_V);
  covariance += J * v.localizer->covariance * J.transpose();
  if (planar) covariance = planarCovariance(covariance);
  VehicleEstimate out;
  out.T_G_V = T_G_V;
  out.covariance = symmetric(covariance);
  out.sources.push_back({v.view.target_id, camera.camera_id, camera.forward ? 2 : 3});
  out.depth = v.localizer->depth;
  return out;
}

SeedResult seedEstimate(const std::vector<const Sighting*>& views, bool planar, double default_distance_m) {
  SeedResult result;
  std::vector<VehicleEstimate> per_view;
  for (const Sighting* v : views) {
    if (!v->homography) continue;
    const int candidate = seedCandidate(*v->homography);
    if (candidate < 0) continue;
    const double d =
        v->homography->reference_distance_m > 0 ? v->homography->reference_distance_m : default_distance_m;
    SeedEvent event{};
    const ReferenceView reference =
        v->reference ? *v->reference : canonicalReferenceView(v->corners_T, v->camera->K, d);
    auto estimate = seedViewEstimate(*v, reference, candidate, planar, &event);
    if (!estimate) {
      if (event == SeedEvent::kCovarianceFailed) result.events.push_back(event);
      continue;
    }
    per_view.push_back(std::move(*estimate));
  }
  if (per_view.empty()) return result;
  std::vector<PoseWithCovariance> poses;
  for (const auto& e : per_view) poses.push_back({e.T_G_V, e.covariance});
  const GatedMean mean = gatedMean(poses, planar);
  VehicleEstimate out;
  out.T_G_V = mean.T;
  out.covariance = mean.covariance;
  for (std::size_t i = 0; i < per_view.size(); ++i) {
    out.depth = std::max(out.depth, per_view[i].depth);  // as before: every view's depth, kept or not
    if (mean.kept[i]) {
      out.sources.push_back(per_view[i].sources.front());
    } else {
      result.events.push_back(SeedEvent::kOutlierDropped);
    }
  }
  result.estimate = out;
  return result;
}

}  // namespace daisy::localization
