#include "geometry/pose_estimation.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "geometry/rotation.hpp"

namespace daisy::geometry {
namespace {

enum class Problem { kBody, kTarget };

// At most 6 parameters: fixed-capacity matrices keep the solver free of heap allocations.
using MatrixN = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
using VectorN = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;
using Jacobian = Eigen::Matrix<double, 2, Eigen::Dynamic, 0, 2, 6>;

/// Indices into (δt, δθ) of the estimated degrees of freedom.
std::vector<int> freeParameters(PoseModel model) {
  switch (model) {
    case PoseModel::kFull6Dof: return {0, 1, 2, 3, 4, 5};
    case PoseModel::kPlanar3Dof: return {0, 1, 5};
    case PoseModel::kLevel4Dof: return {0, 1, 2, 5};
  }
  return {};
}

struct Linearization {
  MatrixN JtWJ;
  VectorN JtWr;
  double cost = 0;
  bool in_front = true;
};

/// Point in the camera frame and its derivative with respect to (δt, δθ).
void cameraPoint(const PoseObservation& o, const Pose& T_G_B, Problem problem, Eigen::Vector3d& p_C,
                 Eigen::Matrix<double, 3, 6>& dp_C) {
  const Eigen::Matrix3d& R = T_G_B.linear();
  const Eigen::Vector3d& t = T_G_B.translation();
  if (problem == Problem::kBody) {
    // p_B = Rᵀ (p_G - t); p_C = T_C_B p_B.
    const Pose T_C_B = o.T_camera.inverse();
    const Eigen::Vector3d p_B = R.transpose() * (o.point - t);
    p_C = T_C_B * p_B;
    dp_C.leftCols<3>() = -T_C_B.linear() * R.transpose();
    dp_C.rightCols<3>() = T_C_B.linear() * R.transpose() * skew(o.point - t);
  } else {
    // p_G = R p_B + t; p_C = T_C_G p_G.
    const Pose T_C_G = o.T_camera.inverse();
    const Eigen::Vector3d Rp = R * o.point;
    p_C = T_C_G * (Rp + t);
    dp_C.leftCols<3>() = T_C_G.linear();
    dp_C.rightCols<3>() = -T_C_G.linear() * skew(Rp);
  }
}

Linearization linearize(const std::vector<PoseObservation>& observations, const Pose& T_G_B, Problem problem,
                        const std::vector<int>& free) {
  const int n = static_cast<int>(free.size());
  Linearization lin;
  lin.JtWJ = MatrixN::Zero(n, n);
  lin.JtWr = VectorN::Zero(n);
  for (const auto& o : observations) {
    Eigen::Vector3d p_C;
    Eigen::Matrix<double, 3, 6> dp_C;
    cameraPoint(o, T_G_B, problem, p_C, dp_C);
    if (!(p_C.z() > 0)) {
      lin.in_front = false;
      return lin;
    }
    const double fx = o.K(0, 0), fy = o.K(1, 1), s = o.K(0, 1);
    const double iz = 1.0 / p_C.z();
    const double x = p_C.x() * iz, y = p_C.y() * iz;
    const Eigen::Vector2d predicted(fx * x + s * y + o.K(0, 2), fy * y + o.K(1, 2));
    const Eigen::Vector2d r = predicted - o.pixel_px;
    Eigen::Matrix<double, 2, 3> dproj;
    dproj << fx * iz, s * iz, -(fx * x + s * y) * iz, 0, fy * iz, -fy * y * iz;
    const Eigen::Matrix<double, 2, 6> J6 = dproj * dp_C;
    Jacobian J(2, n);
    for (int k = 0; k < n; ++k) J.col(k) = J6.col(free[static_cast<size_t>(k)]);
    const Eigen::Matrix2d W = o.covariance_px.inverse();
    lin.JtWJ.noalias() += J.transpose() * W * J;
    lin.JtWr.noalias() += J.transpose() * W * r;
    lin.cost += r.dot(W * r);
  }
  return lin;
}

double sumSquaredPixels(const std::vector<PoseObservation>& observations, const Pose& T_G_B, Problem problem) {
  double sum = 0;
  for (const auto& o : observations) {
    Eigen::Vector3d p_C;
    Eigen::Matrix<double, 3, 6> unused;
    cameraPoint(o, T_G_B, problem, p_C, unused);
    const Eigen::Vector3d q = o.K * (p_C / p_C.z());
    sum += (q.head<2>() - o.pixel_px).squaredNorm();
  }
  return sum;
}

Pose applyStep(const Pose& T, const VectorN& step, const std::vector<int>& free) {
  Eigen::Matrix<double, 6, 1> delta = Eigen::Matrix<double, 6, 1>::Zero();
  for (size_t k = 0; k < free.size(); ++k) delta(free[k]) = step(static_cast<Eigen::Index>(k));
  Pose result = T;
  result.linear() = expSO3(delta.tail<3>()) * T.linear();
  result.translation() = T.translation() + delta.head<3>();
  return result;
}

PoseEstimate solve(const std::vector<PoseObservation>& observations, const Pose& T_initial, PoseModel model,
                   Problem problem, const PoseEstimationOptions& options) {
  PoseEstimate estimate;
  estimate.T_G_B = T_initial;
  const std::vector<int> free = freeParameters(model);
  if (2 * observations.size() < free.size() + (model == PoseModel::kFull6Dof ? 2 : 1)) {
    estimate.status = PoseStatus::kTooFewPoints;
    return estimate;
  }
  if (!T_initial.matrix().allFinite()) {
    estimate.status = PoseStatus::kNonFinite;
    return estimate;
  }
  for (const auto& o : observations) {
    if (!o.K.allFinite() || !o.T_camera.matrix().allFinite() || !o.point.allFinite() || !o.pixel_px.allFinite() ||
        !o.covariance_px.allFinite()) {
      estimate.status = PoseStatus::kNonFinite;
      return estimate;
    }
  }

  Pose T = T_initial;
  Linearization lin = linearize(observations, T, problem, free);
  if (!lin.in_front) {
    estimate.status = PoseStatus::kBehindCamera;
    return estimate;
  }
  double lambda = 1e-6;
  bool converged = false;
  int iteration = 0;
  for (; iteration < options.max_iterations && !converged; ++iteration) {
    bool accepted = false;
    for (int attempt = 0; attempt < 10 && !accepted; ++attempt) {
      MatrixN A = lin.JtWJ;
      A.diagonal() *= (1 + lambda);
      const VectorN step = A.ldlt().solve(-lin.JtWr);
      if (!step.allFinite()) break;
      const Pose candidate = applyStep(T, step, free);
      Linearization next = linearize(observations, candidate, problem, free);
      if (next.in_front && next.cost <= lin.cost) {
        T = candidate;
        const double decrease = lin.cost - next.cost;
        lin = std::move(next);
        lambda = std::max(lambda * 0.1, 1e-12);
        accepted = true;
        converged = step.cwiseAbs().maxCoeff() < options.step_tolerance ||
                    decrease <= options.relative_cost_tolerance * lin.cost;
      } else {
        lambda *= 10;
      }
    }
    if (!accepted) converged = true;  // no descent direction left: at a minimum to machine precision
  }
  estimate.iterations = iteration;
  estimate.T_G_B = T;
  const Eigen::SelfAdjointEigenSolver<MatrixN> eigen(lin.JtWJ);
  const double largest = eigen.eigenvalues().maxCoeff();
  if (!(eigen.eigenvalues().minCoeff() > 1e-12 * largest)) {
    estimate.status = PoseStatus::kDegenerate;
    return estimate;
  }
  const MatrixN covariance = lin.JtWJ.inverse();
  for (size_t i = 0; i < free.size(); ++i)
    for (size_t j = 0; j < free.size(); ++j)
      estimate.covariance(free[i], free[j]) = covariance(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
  estimate.rms_px = std::sqrt(sumSquaredPixels(observations, T, problem) / static_cast<double>(observations.size()));
  estimate.status = converged ? PoseStatus::kOk : PoseStatus::kNotConverged;
  return estimate;
}

}  // namespace

const char* toString(PoseStatus status) {
  switch (status) {
    case PoseStatus::kOk: return "ok";
    case PoseStatus::kTooFewPoints: return "too few points for the model";
    case PoseStatus::kNonFinite: return "an input is NaN or infinite";
    case PoseStatus::kBehindCamera: return "a point is behind its camera";
    case PoseStatus::kDegenerate: return "the pose is not observable from these points";
    case PoseStatus::kNotConverged: return "the iteration limit was reached";
  }
  return "unknown";
}

PoseEstimate estimateBodyPose(const std::vector<PoseObservation>& observations, const Pose& T_G_B_initial,
                              PoseModel model, const PoseEstimationOptions& options) {
  return solve(observations, T_G_B_initial, model, Problem::kBody, options);
}

PoseEstimate estimateTargetPose(const std::vector<PoseObservation>& observations, const Pose& T_G_B_initial,
                                PoseModel model, const PoseEstimationOptions& options) {
  return solve(observations, T_G_B_initial, model, Problem::kTarget, options);
}

Pose planarPose(const Pose& T, double z) {
  Pose planar = Pose::Identity();
  planar.linear() = yawRotation(yawOf(T.linear()));
  planar.translation() << T.translation().x(), T.translation().y(), z;
  return planar;
}

}  // namespace daisy::geometry
