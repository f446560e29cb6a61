#include "geometry/pose_estimation.hpp"

#include <Eigen/Dense>
#include <array>
#include <cmath>

#include "geometry/rotation.hpp"

namespace daisy::geometry {
namespace {

enum class Problem { kBody, kTarget };

/// Indices into (δt, δθ) of the estimated degrees of freedom.
template <int N>
using FreeParameters = std::array<int, N>;
constexpr FreeParameters<6> kFull = {0, 1, 2, 3, 4, 5};
constexpr FreeParameters<3> kPlanar = {0, 1, 5};
constexpr FreeParameters<4> kLevel = {0, 1, 2, 5};

/// Normal equations at one pose; fixed-size so the solver allocates nothing but the camera inverses.
template <int N>
struct Linearization {
  Eigen::Matrix<double, N, N> JtWJ = Eigen::Matrix<double, N, N>::Zero();
  Eigen::Matrix<double, N, 1> JtWr = Eigen::Matrix<double, N, 1>::Zero();
  double cost = 0;        // Σ rᵀ W r
  double squared_px = 0;  // Σ |r|²
  bool in_front = true;
};

/// Point in the camera frame and its derivative with respect to (δt, δθ). `T_C_camera` is the
/// inverse of the observation's camera pose (T_C_B for the body problem, T_C_G for the target one).
void cameraPoint(const PoseObservation& o, const Eigen::Isometry3d& T_C_camera, const Pose& T_G_B, Problem problem,
                 Eigen::Vector3d& p_C, Eigen::Matrix<double, 3, 6>& dp_C) {
  const Eigen::Matrix3d& R = T_G_B.linear();
  const Eigen::Vector3d& t = T_G_B.translation();
  if (problem == Problem::kBody) {
    // p_B = Rᵀ (p_G - t); p_C = T_C_B p_B.
    const Eigen::Matrix3d R_C_G = T_C_camera.linear() * R.transpose();
    const Eigen::Vector3d p_G_minus_t = o.point - t;
    p_C = R_C_G * p_G_minus_t + T_C_camera.translation();
    dp_C.leftCols<3>() = -R_C_G;
    dp_C.rightCols<3>() = R_C_G * skew(p_G_minus_t);
  } else {
    // p_G = R p_B + t; p_C = T_C_G p_G.
    const Eigen::Vector3d Rp = R * o.point;
    p_C = T_C_camera * (Rp + t);
    dp_C.leftCols<3>() = T_C_camera.linear();
    dp_C.rightCols<3>() = -T_C_camera.linear() * skew(Rp);
  }
}

using CameraInverses = std::vector<Eigen::Isometry3d>;

template <int N>
Linearization<N> linearize(const std::vector<PoseObservation>& observations, const CameraInverses& inverses,
                           const std::vector<Eigen::Matrix2d>& weights, const Pose& T_G_B, Problem problem,
                           const FreeParameters<N>& free) {
  Linearization<N> lin;
  for (size_t k = 0; k < observations.size(); ++k) {
    const PoseObservation& o = observations[k];
    Eigen::Vector3d p_C;
    Eigen::Matrix<double, 3, 6> dp_C;
    cameraPoint(o, inverses[k], T_G_B, problem, p_C, dp_C);
    if (!(p_C.z() > 0)) {
      lin.in_front = false;
      return lin;
    }
    const double fx = o.K(0, 0), fy = o.K(1, 1), s = o.K(0, 1);
    const double iz = 1.0 / p_C.z();
    const double x = p_C.x() * iz, y = p_C.y() * iz;
    const Eigen::Vector2d r(fx * x + s * y + o.K(0, 2) - o.pixel_px.x(), fy * y + o.K(1, 2) - o.pixel_px.y());
    Eigen::Matrix<double, 2, 3> dproj;
    dproj << fx * iz, s * iz, -(fx * x + s * y) * iz, 0, fy * iz, -fy * y * iz;
    const Eigen::Matrix<double, 2, 6> J6 = dproj * dp_C;
    Eigen::Matrix<double, 2, N> J;
    for (int c = 0; c < N; ++c) J.col(c) = J6.col(free[static_cast<size_t>(c)]);
    const Eigen::Matrix2d& W = weights[k];
    const Eigen::Matrix<double, 2, N> WJ = W * J;
    lin.JtWJ.noalias() += J.transpose() * WJ;
    lin.JtWr.noalias() += WJ.transpose() * r;
    lin.cost += r.dot(W * r);
    lin.squared_px += r.squaredNorm();
  }
  return lin;
}

template <int N>
Pose applyStep(const Pose& T, const Eigen::Matrix<double, N, 1>& step, const FreeParameters<N>& free) {
  Eigen::Matrix<double, 6, 1> delta = Eigen::Matrix<double, 6, 1>::Zero();
  for (int k = 0; k < N; ++k) delta(free[static_cast<size_t>(k)]) = step(k);
  Pose result = T;
  result.linear() = expSO3(delta.tail<3>()) * T.linear();
  result.translation() = T.translation() + delta.head<3>();
  return result;
}

template <int N>
PoseEstimate solve(const std::vector<PoseObservation>& observations, const Pose& T_initial,
                   const FreeParameters<N>& free, Problem problem, const PoseEstimationOptions& options) {
  PoseEstimate estimate;
  estimate.T_G_B = T_initial;
  // Enough residuals to fix the free parameters with one to spare (two for 6 DOF: 3 points have 4 poses).
  if (2 * observations.size() < static_cast<size_t>(N + (N == 6 ? 2 : 1))) {
    estimate.status = PoseStatus::kTooFewPoints;
    return estimate;
  }
  if (!T_initial.matrix().allFinite()) {
    estimate.status = PoseStatus::kNonFinite;
    return estimate;
  }
  CameraInverses inverses;
  std::vector<Eigen::Matrix2d> weights;
  inverses.reserve(observations.size());
  weights.reserve(observations.size());
  for (const auto& o : observations) {
    if (!o.K.allFinite() || !o.T_camera.matrix().allFinite() || !o.point.allFinite() || !o.pixel_px.allFinite() ||
        !o.covariance_px.allFinite() || !(o.covariance_px.determinant() > 0)) {
      estimate.status = PoseStatus::kNonFinite;
      return estimate;
    }
    inverses.push_back(o.T_camera.inverse());
    weights.push_back(o.covariance_px.inverse());
  }

  Pose T = T_initial;
  Linearization<N> lin = linearize<N>(observations, inverses, weights, T, problem, free);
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
      Eigen::Matrix<double, N, N> A = lin.JtWJ;
      A.diagonal() *= (1 + lambda);
      const Eigen::LLT<Eigen::Matrix<double, N, N>> llt(A);  // SPD: Cholesky without pivoting is enough
      if (llt.info() != Eigen::Success) {
        lambda *= 10;
        continue;
      }
      const Eigen::Matrix<double, N, 1> step = llt.solve(-lin.JtWr);
      if (!step.allFinite()) break;
      const Pose candidate = applyStep<N>(T, step, free);
      if (step.cwiseAbs().maxCoeff() < options.step_tolerance) {
        // A step this small cannot raise the cost measurably: take it without linearizing again (the
        // covariance keeps the Jacobian of the previous point, which differs by less than the step).
        T = candidate;
        accepted = true;
        converged = true;
        break;
      }
      Linearization<N> next = linearize<N>(observations, inverses, weights, candidate, problem, free);
      if (next.in_front && next.cost <= lin.cost) {
        T = candidate;
        const double decrease = lin.cost - next.cost;
        lin = next;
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
  // Degenerate when a Cholesky pivot of the normal equations vanishes against the largest (rank deficiency).
  const Eigen::LLT<Eigen::Matrix<double, N, N>> llt(lin.JtWJ);
  const Eigen::Matrix<double, N, 1> pivots = llt.matrixLLT().diagonal().cwiseAbs2();
  if (llt.info() != Eigen::Success || !(pivots.minCoeff() > 1e-12 * pivots.maxCoeff())) {
    estimate.status = PoseStatus::kDegenerate;
    return estimate;
  }
  const Eigen::Matrix<double, N, N> covariance = lin.JtWJ.inverse();  // fixed size: no blocked solve
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) estimate.covariance(free[static_cast<size_t>(i)], free[static_cast<size_t>(j)]) = covariance(i, j);
  estimate.rms_px = std::sqrt(lin.squared_px / static_cast<double>(observations.size()));
  estimate.status = converged ? PoseStatus::kOk : PoseStatus::kNotConverged;
  return estimate;
}

PoseEstimate solve(const std::vector<PoseObservation>& observations, const Pose& T_initial, PoseModel model,
                   Problem problem, const PoseEstimationOptions& options) {
  switch (model) {
    case PoseModel::kFull6Dof: return solve<6>(observations, T_initial, kFull, problem, options);
    case PoseModel::kPlanar3Dof: return solve<3>(observations, T_initial, kPlanar, problem, options);
    case PoseModel::kLevel4Dof: return solve<4>(observations, T_initial, kLevel, problem, options);
  }
  return {};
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
