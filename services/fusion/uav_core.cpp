#include "fusion/uav_core.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>

#include "geometry/plane_pose.hpp"
#include "geometry/uav_regulation.hpp"
#include "localization/pose_jacobians.hpp"
#include "geometry/target_corners.hpp"
#include "runtime/ids.hpp"

namespace daisy::services::fusion {
namespace {

using geometry::Points2;
using geometry::Pose;
using localization::TargetView;
using localization::UavErrorEstimate;
using localization::UavHomographySample;
using localization::UavTrack;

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
    : site_(std::move(site)), options_(options), source_id_(runtime::stableId("fusion/" + site_.mothership)) {}

UavOutcome UavCore::onHomography(const UavHomographySample& h) {
  UavOutcome out;
  const localization::UavDrone* drone = site_.drone(h.uav_id);
  if (h.camera_id != site_.camera_id || drone == nullptr) return out;
  const Eigen::Matrix3d A = site_.camera.K();
  const Eigen::Matrix3d flip = localization::paperFrameFlip();
  const Points2 plane = geometry::planeCorners(site_.target_width_m, site_.target_height_m);
  const bool reference_seen = h.reference && h.reference->target_id == site_.reference_id;

  // The camera in G from the reference object; every drone's pose hangs on it.
  std::optional<geometry::PlanePoseResult> camera_from_ref;
  Pose T_G_C = Pose::Identity();
  localization::Matrix6 covariance_G_C = localization::Matrix6::Zero();
  if (reference_seen) {
    camera_from_ref = geometry::estimatePlanePose(plane, localization::pixelsOf(*h.reference), A,
                                                  localization::meanCornerSigma(*h.reference));
    if (camera_from_ref->ok()) {
      T_G_C = site_.T_G_Fstar * camera_from_ref->T_C_T.inverse();
      // The camera's pose from its view of the reference object, the lever arm included.
      covariance_G_C =
          through(localization::cameraFromTargetJacobian(T_G_C, camera_from_ref->T_C_T), camera_from_ref->covariance);
      if (h.stamp_ns > mothership_stamp_ns_) {
        mothership_stamp_ns_ = h.stamp_ns;
        UavPose mothership;
        mothership.vehicle_id = site_.mothership_id;
        mothership.stamp_ns = h.stamp_ns;
        mothership.estimate.T_G_V = T_G_C * site_.T_V_C.inverse();
        mothership.estimate.covariance =
            through(localization::composeJacobian(T_G_C, mothership.estimate.T_G_V), covariance_G_C);
        mothership.estimate.sources.push_back({site_.reference_id, site_.camera_id, 0});
        out.poses.push_back(std::move(mothership));
      }
    }
  }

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

  if (error.status == UavTrack::kTracked && camera_from_ref && camera_from_ref->ok()) {
    const geometry::PlanePoseResult drone_pose = geometry::estimatePlanePose(
        plane, localization::pixelsOf(*h.drone), A, localization::meanCornerSigma(*h.drone));
    if (drone_pose.ok()) {
      UavPose pose;
      pose.vehicle_id = drone->uav_id;
      pose.stamp_ns = h.stamp_ns;
      const Pose T_G_F = T_G_C * drone_pose.T_C_T;
      pose.estimate.T_G_V = T_G_F * drone->T_V_F.inverse();
      // The camera's uncertainty (its lever arm to the drone included) and the drone's view, independent.
      const localization::Matrix6 covariance_G_F =
          through(localization::composeJacobian(T_G_C, T_G_F), covariance_G_C) +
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
