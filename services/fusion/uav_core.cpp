#include "fusion/uav_core.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>

#include "geometry/plane_pose.hpp"
#include "geometry/target_corners.hpp"
#include "geometry/uav_regulation.hpp"
#include "localization/pose_jacobians.hpp"
#include "localization/pose_mixture.hpp"
#include "runtime/ids.hpp"

namespace daisy::services::fusion {
namespace {

using geometry::Points2;
using geometry::Pose;
using localization::TargetView;
using localization::UavErrorEstimate;
using localization::UavHomographySample;
using localization::UavTrack;

/// A mothership fix is counted ambiguous when the runner-up solution has at least this weight in it.
constexpr double kAmbiguousWeight = 0.01;

Eigen::Matrix<double, 6, 1> errorVector(const geometry::uav::RegulationError& e) {
  Eigen::Matrix<double, 6, 1> v;
  v << e.e_v, e.e_w;
  return v;
}

/// J Σ Jᵀ.
localization::Matrix6 through(const localization::Matrix6& J, const localization::Matrix6& covariance) {
  return localization::symmetric(J * covariance * J.transpose());
}

/// First order: J C Jᵀ over the 32 corner coordinates (current drone, current reference, goal drone, goal
/// reference), J by forward differences of the whole chain from the corners (homographies included). nullopt when a perturbed
/// chain fails (degenerate corners). `h` is tracked: it has the drone's and the reference object's views.
std::optional<Eigen::Matrix<double, 6, 6>> errorCovariance(const UavHomographySample& h,
                                                           const geometry::uav::RegulationError& e,
                                                           const Eigen::Matrix3d& A, const Eigen::Matrix3d& R_star_r,
                                                           bool level) {
  geometry::uav::UavImagePoints points = localization::imagePointsOf(h);
  const std::array<const TargetView*, 4> sources{&*h.drone, &*h.reference, &h.desired, &h.reference_apriori};
  std::array<Points2*, 4> sets{&points.uav_px, &points.reference_px, &points.desired_px, &points.reference_apriori_px};
  using namespace geometry::uav;
  const std::array<unsigned, 4> set_bits{kUavPoints, kReferencePoints, kDesiredPoints, kReferenceAprioriPoints};
  const UavHomographies base = localization::homographiesOf(h);
  const Eigen::Matrix<double, 6, 1> e0 = errorVector(e);
  Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Zero();
  constexpr double kStep_px = 1e-3;
  for (std::size_t s = 0; s < 4; ++s) {
    for (std::size_t c = 0; c < 4; ++c) {
      Eigen::Matrix<double, 6, 2> J;
      for (int axis = 0; axis < 2; ++axis) {
        (*sets[s])[c][axis] += kStep_px;
        // Only what depends on the moved corner is estimated again.
        const auto ep = regulationErrorFromHomographies(updateUavHomographies(base, points, A, R_star_r, set_bits[s]),
                                                        points, A, R_star_r, level);
        (*sets[s])[c][axis] -= kStep_px;
        if (!ep.ok()) return std::nullopt;
        J.col(axis) = (errorVector(ep) - e0) / kStep_px;
      }
      cov += J * sources[s]->covariances_px2[c] * J.transpose();
    }
  }
  if (!cov.allFinite()) return std::nullopt;
  return Eigen::Matrix<double, 6, 6>(0.5 * (cov + cov.transpose()));
}

}  // namespace

UavCore::UavCore(UavSite site, UavOptions options)
    : site_(std::move(site)),
      options_(options),
      source_id_(runtime::stableId("fusion/" + site_.mothership)),
      mothership_track_(options_.mothership_track) {}

const std::optional<localization::VehicleEstimate>& UavCore::cameraAt(const UavHomographySample& h,
                                                                      UavOutcome& out) {
  if (h.stamp_ns == camera_stamp_ns_) return camera_;
  camera_.reset();
  if (h.stamp_ns < camera_stamp_ns_ || !h.reference || h.reference->target_id != site_.reference_id)
    return camera_;
  camera_stamp_ns_ = h.stamp_ns;
  const Eigen::Matrix3d A = site_.camera.K();
  const Points2 plane = geometry::planeCorners(site_.target_width_m, site_.target_height_m);
  const Points2 pixels = localization::pixelsOf(*h.reference);
  const double sigma_px = localization::meanCornerSigma(*h.reference);
  const geometry::PlanePoseResult best = geometry::estimatePlanePose(plane, pixels, A, sigma_px);
  if (!best.ok()) return camera_;

  // Each planar-pose solution as a fix of the mothership (T_G_V, its covariance with the lever arm of the
  // camera's attitude error), weighed by how well it fits the corners and continues the track.
  const auto candidateOf = [&](const geometry::PlanePoseResult& view) {
    const Pose T_G_C = site_.T_G_Fstar * view.T_C_T.inverse();
    const localization::Matrix6 covariance_G_C =
        through(localization::cameraFromTargetJacobian(T_G_C, view.T_C_T), view.covariance);
    localization::PoseCandidate c;
    c.T_G_V = T_G_C * site_.T_V_C.inverse();
    c.covariance = through(localization::composeJacobian(T_G_C, c.T_G_V), covariance_G_C);
    c.cost = static_cast<double>(2 * pixels.size()) * view.rms_px * view.rms_px / (sigma_px * sigma_px);
    c.cost += mothership_track_.distance2(h.stamp_ns, c.T_G_V, c.covariance).value_or(0);
    return c;
  };
  std::vector<localization::PoseCandidate> candidates{candidateOf(best)};
  if (const auto other = geometry::runnerUpPlanePose(plane, pixels, A, sigma_px, best))
    candidates.push_back(candidateOf(*other));
  // Where neither the corners nor the track tell the two apart, the fix spans both.
  const localization::PoseMixture fix = localization::mixPoses(candidates);
  if (fix.other_weight > kAmbiguousWeight) out.counters.emplace_back("mothership.ambiguous");
  const localization::TrackCheck check = mothership_track_.update(h.stamp_ns, fix.T_G_V, fix.covariance);
  out.counters.push_back(std::string("mothership.") + localization::toString(check.decision));
  if (!localization::isTaken(check.decision)) return camera_;

  const localization::CoastedPose filtered = *mothership_track_.filtered();
  UavPose mothership;
  mothership.vehicle_id = site_.mothership_id;
  mothership.stamp_ns = h.stamp_ns;
  mothership.estimate.T_G_V = filtered.T_G_V;
  mothership.estimate.covariance = filtered.covariance;
  mothership.estimate.sources.push_back({site_.reference_id, site_.camera_id, 0});
  localization::VehicleEstimate camera;
  camera.T_G_V = filtered.T_G_V * site_.T_V_C;
  camera.covariance =
      through(localization::composeJacobian(filtered.T_G_V, camera.T_G_V), filtered.covariance);
  out.poses.push_back(std::move(mothership));
  camera_ = std::move(camera);
  return camera_;
}

UavOutcome UavCore::onHomography(const UavHomographySample& h) {
  UavOutcome out;
  const localization::UavDrone* drone = site_.drone(h.uav_id);
  if (h.camera_id != site_.camera_id || drone == nullptr) return out;
  const Eigen::Matrix3d A = site_.camera.K();
  const Eigen::Matrix3d flip = localization::paperFrameFlip();
  const Points2 plane = geometry::planeCorners(site_.target_width_m, site_.target_height_m);
  const bool reference_seen = h.reference && h.reference->target_id == site_.reference_id;
  // The camera in G from the reference object; every drone's pose hangs on it.
  const std::optional<localization::VehicleEstimate> camera = cameraAt(h, out);

  UavErrorEstimate error;
  error.uav_id = drone->uav_id;
  error.stamp_ns = h.stamp_ns;
  error.reference_depth_m = h.reference_depth_m;
  if (h.status != UavTrack::kTracked || !h.drone || !reference_seen) {
    error.status = h.status == UavTrack::kTracked ? UavTrack::kLost : h.status;
    error.detail = h.status == UavTrack::kTracked ? "the sample lacks the drone's or the reference object's corners" : h.detail;
    out.errors.push_back(std::move(error));
    return out;
  }
  const geometry::uav::RegulationError e = geometry::uav::regulationErrorFromHomographies(
      localization::homographiesOf(h), localization::imagePointsOf(h), A, h.R_star_r, options_.level);
  const auto finite = [](const auto& m) { return m.allFinite(); };
  if (!e.ok() || !finite(e.e_v) || !finite(e.e_w) || !(e.depth_ratio_1 > 0) || !(e.alpha_1 > 0)) {
    error.status = UavTrack::kAmbiguous;
    error.detail = e.ok() ? "depth ratios not positive" : e.detail;
    out.errors.push_back(std::move(error));
    return out;
  }
  error.status = UavTrack::kTracked;
  error.e_v = e.e_v;
  error.e_omega = e.e_w;
  error.m_e = e.m_e;
  error.R_prime = e.R_prime * flip;
  error.R_rd = e.R_rd * flip;
  error.depth_ratios = {e.alpha_1, e.alpha_r1, e.alpha_rd1, e.depth_ratio_1};

  if (options_.covariance) {
    const auto cov = errorCovariance(h, e, A, h.R_star_r, options_.level);
    if (!cov) {
      error.status = UavTrack::kAmbiguous;
      error.detail = "the errors' uncertainty could not be propagated (degenerate corners)";
      out.errors.push_back(std::move(error));
      return out;
    }
    error.covariance = *cov;
    const double sigma_max = std::sqrt(cov->diagonal().maxCoeff());
    if (sigma_max > options_.max_sigma) {
      error.status = UavTrack::kAmbiguous;
      error.detail = "uncertainty " + std::to_string(sigma_max) + " above " + std::to_string(options_.max_sigma);
    }
  }

  if (error.status == UavTrack::kTracked && camera) {
    const geometry::PlanePoseResult drone_pose = geometry::estimatePlanePose(
        plane, localization::pixelsOf(*h.drone), A, localization::meanCornerSigma(*h.drone));
    if (drone_pose.ok()) {
      UavPose pose;
      pose.vehicle_id = drone->uav_id;
      pose.stamp_ns = h.stamp_ns;
      const Pose& T_G_C = camera->T_G_V;
      const Pose T_G_F = T_G_C * drone_pose.T_C_T;
      pose.estimate.T_G_V = T_G_F * drone->T_V_F.inverse();
      // The camera's uncertainty (its lever arm to the drone included) and the drone's view, independent.
      const localization::Matrix6 covariance_G_F =
          through(localization::composeJacobian(T_G_C, T_G_F), camera->covariance) +
          through(localization::cameraToWorldJacobian(T_G_C), drone_pose.covariance);
      pose.estimate.covariance =
          through(localization::composeJacobian(T_G_F, pose.estimate.T_G_V), covariance_G_F);
      pose.estimate.sources.push_back({drone->target_id, site_.camera_id, 0});
      out.poses.push_back(std::move(pose));
    }
  }
  out.errors.push_back(std::move(error));
  return out;
}

}  // namespace daisy::services::fusion
