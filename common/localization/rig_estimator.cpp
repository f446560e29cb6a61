#include "localization/rig_estimator.hpp"

#include <algorithm>

#include "geometry/plane_pose.hpp"
#include "geometry/pose_estimation.hpp"
#include "geometry/target_corners.hpp"
#include "localization/pose_jacobians.hpp"

namespace daisy::localization {
namespace {

/// The first-order covariance of the weighted least-squares body pose T_G_B when the corners of a target
/// share that target's pose error: H⁻¹ Jᵀ W Σ_r W J H⁻¹, H = Jᵀ W J, with W the weights the estimate
/// used and Σ_r the corners' pixel covariances plus B_i Σ_T B_jᵀ for every two corners i, j of one
/// target (B: targetPixelJacobian). Weighting the corners as independent, as the estimate does, leaves
/// out the off-diagonal blocks: the shared error then averages down over the corners as if it were
/// noise. J by central differences of the projections over the free axes.
Matrix6 sharedTargetCovariance(const std::vector<geometry::PoseObservation>& observations,
                               const std::vector<const Sighting*>& owners, const Pose& T_G_B, bool planar) {
  const std::vector<int> axes = planar ? std::vector<int>{0, 1, 5} : std::vector<int>{0, 1, 2, 3, 4, 5};
  const auto n = static_cast<Eigen::Index>(observations.size());
  const auto k = static_cast<Eigen::Index>(axes.size());
  const auto project = [](const geometry::PoseObservation& o, const Pose& T_G_B_) {
    return (o.K * ((T_G_B_ * o.T_camera).inverse() * o.point)).hnormalized().eval();
  };
  Eigen::MatrixXd J(2 * n, k), W = Eigen::MatrixXd::Zero(2 * n, 2 * n), R = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  const double h = 1e-6;
  for (Eigen::Index a = 0; a < k; ++a) {
    mapping::Vector6 delta = mapping::Vector6::Zero();
    delta(axes[static_cast<std::size_t>(a)]) = h;
    const Pose plus = mapping::applyPerturbation(delta, T_G_B), minus = mapping::applyPerturbation(-delta, T_G_B);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto& o = observations[static_cast<std::size_t>(i)];
      J.block<2, 1>(2 * i, a) = (project(o, plus) - project(o, minus)) / (2 * h);
    }
  }
  std::vector<Eigen::Matrix<double, 2, 6>> B(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& o = observations[static_cast<std::size_t>(i)];
    const Sighting* v = owners[static_cast<std::size_t>(i)];
    W.block<2, 2>(2 * i, 2 * i) = o.covariance_px.inverse();
    R.block<2, 2>(2 * i, 2 * i) = v->view.covariances_px2[static_cast<std::size_t>(i % 4)];
    const Pose T_C_G = (T_G_B * o.T_camera).inverse();
    const Eigen::Vector3d s = v->corners_T[static_cast<std::size_t>(i % 4)];
    B[static_cast<std::size_t>(i)] = targetPixelJacobian(v->localizer->T_G_T, s, T_C_G, o.K);
  }
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      const Sighting* vi = owners[static_cast<std::size_t>(i)];
      const Sighting* vj = owners[static_cast<std::size_t>(j)];
      if (vi->view.target_id != vj->view.target_id) continue;  // one target seen by two cameras shares it too
      R.block<2, 2>(2 * i, 2 * j) +=
          B[static_cast<std::size_t>(i)] * vi->localizer->covariance * B[static_cast<std::size_t>(j)].transpose();
    }
  const Eigen::MatrixXd G = J.transpose() * W;
  const Eigen::MatrixXd H_inverse = (G * J).ldlt().solve(Eigen::MatrixXd::Identity(k, k));
  const Eigen::MatrixXd C = H_inverse * G * R * G.transpose() * H_inverse;
  Matrix6 out = Matrix6::Zero();
  for (Eigen::Index a = 0; a < k; ++a)
    for (Eigen::Index b = 0; b < k; ++b) out(axes[static_cast<std::size_t>(a)], axes[static_cast<std::size_t>(b)]) = C(a, b);
  return symmetric(out);
}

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
  std::vector<geometry::PoseObservation> observations;
  std::vector<const Sighting*> owners;  // of each observation
  auto solveFrom = [&](const Pose& initial_any) -> std::optional<geometry::PoseEstimate> {
    const Pose initial = options.planar ? geometry::planarPose(initial_any, 0.0) : initial_any;
    observations.clear();
    owners.clear();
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
        owners.push_back(v);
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
  out.covariance = sharedTargetCovariance(observations, owners, estimate->T_G_B, options.planar);
  out.rms_px = estimate->rms_px;
  for (const Sighting* v : views) {
    out.sources.push_back({v->view.target_id, v->camera->camera_id, 0});
    out.depth = std::max(out.depth, v->localizer->depth);
  }
  return out;
}

}  // namespace daisy::localization
