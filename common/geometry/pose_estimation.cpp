#include "geometry/pose_estimation.hpp"

#include <Eigen/Dense>
#include <array>
#include <cmath>

#include "geometry/rotation.hpp"
#include "geometry/small_cholesky.hpp"

namespace daisy::geometry {
namespace {

enum class Problem { kBody, kTarget };

/// Indices into (δt, δθ) of the estimated degrees of freedom.
template <int N>
using FreeParameters = std::array<int, N>;
constexpr FreeParameters<6> kFull = {0, 1, 2, 3, 4, 5};
constexpr FreeParameters<3> kPlanar = {0, 1, 5};
constexpr FreeParameters<4> kLevel = {0, 1, 2, 5};

/// Whitened normal equations at one pose (lower triangle of JᵀWJ); fixed-size so the solver allocates
/// nothing per iteration.
template <int N>
struct Linearization {
  Eigen::Matrix<double, N, N> JtWJ = Eigen::Matrix<double, N, N>::Zero();
  Eigen::Matrix<double, N, 1> JtWr = Eigen::Matrix<double, N, 1>::Zero();
  double cost = 0;        // Σ rᵀ W r
  double squared_px = 0;  // Σ |r|²
  bool in_front = true;
};

/// What the solver precomputes per observation: the camera's inverse pose and the whitening factor.
struct Prepared {
  Eigen::Matrix3d R_C_camera;  // rotation of T_camera⁻¹ (T_C_B for the body problem, T_C_G for the target)
  Eigen::Vector3d t_C_camera;
  Eigen::Matrix2d L;  // Lᵀ L = covariance⁻¹, so |L r|² = rᵀ W r
};

/// Upper-triangular L with Lᵀ L = C⁻¹ for a positive-definite 2x2 C, in closed form.
Eigen::Matrix2d whitening(const Eigen::Matrix2d& C) {
  const double det = C(0, 0) * C(1, 1) - C(0, 1) * C(1, 0);
  const double w00 = C(1, 1) / det, w01 = -0.5 * (C(0, 1) + C(1, 0)) / det, w11 = C(0, 0) / det;
  const double l00 = std::sqrt(w00);
  Eigen::Matrix2d L;
  L << l00, w01 / l00, 0, std::sqrt(w11 - w01 * w01 / w00);
  return L;
}

/// Point in the camera frame and its derivative with respect to (δt, δθ), in factored form:
/// ∂p_C/∂δt = R_C_frame and ∂p_C/∂δθ = -R_C_frame [lever]x.
void cameraPoint(const PoseObservation& o, const Prepared& c, const Pose& T_G_B, Problem problem,
                 Eigen::Vector3d& p_C, Eigen::Matrix3d& R_C_frame, Eigen::Vector3d& lever) {
  const Eigen::Matrix3d& R = T_G_B.linear();
  const Eigen::Vector3d& t = T_G_B.translation();
  if (problem == Problem::kBody) {
    // p_B = Rᵀ (p_G - t); p_C = T_C_B p_B: ∂p_C/∂δt = -R_C_G, ∂p_C/∂δθ = R_C_G [p_G - t]x.
    R_C_frame = c.R_C_camera * R.transpose();
    lever = o.point - t;
    p_C = R_C_frame * lever + c.t_C_camera;
    R_C_frame = -R_C_frame;  // then -R_C_frame [lever]x = R_C_G [p_G - t]x
  } else {
    // p_G = R p_B + t; p_C = T_C_G p_G: ∂p_C/∂δt = R_C_G, ∂p_C/∂δθ = -R_C_G [R p_B]x.
    lever = R * o.point;
    p_C = c.R_C_camera * (lever + t) + c.t_C_camera;
    R_C_frame = c.R_C_camera;
  }
}

template <int N>
Linearization<N> linearize(const std::vector<PoseObservation>& observations, const std::vector<Prepared>& prepared,
                           const Pose& T_G_B, Problem problem, const FreeParameters<N>& free) {
  Linearization<N> lin;
  for (size_t k = 0; k < observations.size(); ++k) {
    const PoseObservation& o = observations[k];
    const Prepared& c = prepared[k];
    Eigen::Vector3d p_C, lever;
    Eigen::Matrix3d R_C_frame;
    cameraPoint(o, c, T_G_B, problem, p_C, R_C_frame, lever);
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
    // Whitened: rows of L · dproj · [R_C_frame | -R_C_frame [lever]x]; a row m of M R_C_frame gives
    // -m [lever]x = lever × m for the rotation part.
    const Eigen::Matrix<double, 2, 3> M = (c.L * dproj) * R_C_frame;
    Eigen::Matrix<double, 2, 6> J6;
    J6.leftCols<3>() = M;
    J6.row(0).tail<3>() = lever.cross(M.row(0).transpose()).transpose();
    J6.row(1).tail<3>() = lever.cross(M.row(1).transpose()).transpose();
    const Eigen::Vector2d rw = c.L * r;
    Eigen::Matrix<double, 2, N> J;
    if constexpr (N == 6) {
      J = J6;
    } else {
      for (int col = 0; col < N; ++col) J.col(col) = J6.col(free[static_cast<size_t>(col)]);
    }
    // Lower triangle only: that is all SmallCholesky reads.
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j <= i; ++j) lin.JtWJ(i, j) += J(0, i) * J(0, j) + J(1, i) * J(1, j);
      lin.JtWr(i) += J(0, i) * rw(0) + J(1, i) * rw(1);
    }
    lin.cost += rw.squaredNorm();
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
  std::vector<Prepared> prepared;
  prepared.reserve(observations.size());
  for (const auto& o : observations) {
    if (!o.K.allFinite() || !o.T_camera.matrix().allFinite() || !o.point.allFinite() || !o.pixel_px.allFinite() ||
        !o.covariance_px.allFinite() || !(o.covariance_px(0, 0) > 0) || !(o.covariance_px.determinant() > 0)) {
      estimate.status = PoseStatus::kNonFinite;
      return estimate;
    }
    Prepared c;
    c.R_C_camera = o.T_camera.linear().transpose();
    c.t_C_camera = -(c.R_C_camera * o.T_camera.translation());
    c.L = whitening(o.covariance_px);
    prepared.push_back(c);
  }

  Pose T = T_initial;
  Linearization<N> lin = linearize<N>(observations, prepared, T, problem, free);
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
      const SmallCholesky<N> llt(A);  // SPD: Cholesky without pivoting is enough
      if (!llt.ok()) {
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
      Linearization<N> next = linearize<N>(observations, prepared, candidate, problem, free);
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
  const SmallCholesky<N> llt(lin.JtWJ);
  if (!llt.ok() || !(llt.pivots().minCoeff() > 1e-12 * llt.pivots().maxCoeff())) {
    estimate.status = PoseStatus::kDegenerate;
    return estimate;
  }
  const Eigen::Matrix<double, N, N> covariance = llt.inverse();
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
