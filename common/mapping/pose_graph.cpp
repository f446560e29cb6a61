#include "mapping/pose_graph.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <chrono>
#include <memory>

namespace daisy::mapping {
namespace {

constexpr int kPoseAmbient = 7;  ///< t (3), q (x, y, z, w: Eigen's order)

/// daisy's left perturbation as a Ceres manifold: x ⊞ (δt, δθ) = (t + δt, exp([δθ]x) q), so that the
/// covariance Ceres gives in the tangent space is the one the map uses. (Ceres' own quaternion manifolds
/// take |δ| as the half angle.)
class LeftPoseManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return kPoseAmbient; }
  int TangentSize() const override { return 6; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    const Eigen::Map<const Eigen::Vector3d> dt(delta), dtheta(delta + 3);
    Eigen::Map<Eigen::Vector3d>{x_plus_delta} = Eigen::Map<const Eigen::Vector3d>(x) + dt;
    const double angle = dtheta.norm();
    const Eigen::Quaterniond dq =
        angle > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, dtheta / angle)) : Eigen::Quaterniond::Identity();
    Eigen::Map<Eigen::Quaterniond>{x_plus_delta + 3} = (dq * Eigen::Map<const Eigen::Quaterniond>(x + 3)).normalized();
    return true;
  }
  bool PlusJacobian(const double* x, double* jacobian) const override {
    Eigen::Map<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>> J(jacobian);
    J.setZero();
    J.topLeftCorner<3, 3>().setIdentity();
    J.bottomRightCorner<4, 3>() = rotationBlock(x);
    return true;
  }
  bool Minus(const double* y, const double* x, double* y_minus_x) const override {
    Eigen::Map<Eigen::Vector3d>{y_minus_x} =
        Eigen::Map<const Eigen::Vector3d>(y) - Eigen::Map<const Eigen::Vector3d>(x);
    const Eigen::AngleAxisd d(Eigen::Map<const Eigen::Quaterniond>(y + 3) *
                              Eigen::Map<const Eigen::Quaterniond>(x + 3).conjugate());
    Eigen::Map<Eigen::Vector3d>{y_minus_x + 3} = d.angle() * d.axis();
    return true;
  }
  bool MinusJacobian(const double* x, double* jacobian) const override {
    Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> J(jacobian);
    J.setZero();
    J.topLeftCorner<3, 3>().setIdentity();
    // The rotation block's columns are orthogonal with norm 1/2: its left inverse is 4 × its transpose.
    J.bottomRightCorner<3, 4>() = 4.0 * rotationBlock(x).transpose();
    return true;
  }

 private:
  /// ∂(exp([δθ]x) q)/∂δθ at δθ = 0: column i is ½ (0, e_i) ⊗ q, in (x, y, z, w).
  static Eigen::Matrix<double, 4, 3> rotationBlock(const double* x) {
    const Eigen::Map<const Eigen::Quaterniond> q(x + 3);
    Eigen::Matrix<double, 4, 3> A;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(i);
      A.block<3, 1>(0, i) = 0.5 * (q.w() * e + e.cross(q.vec()));
      A(3, i) = -0.5 * q.vec()(i);
    }
    return A;
  }
};

void poseToParameters(const Pose& T, double* x) {
  Eigen::Map<Eigen::Vector3d>{x} = T.translation();
  Eigen::Map<Eigen::Quaterniond>{x + 3} = Eigen::Quaterniond(T.linear()).normalized();
}

Pose poseFromParameters(const double* x) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::Map<const Eigen::Quaterniond>(x + 3).normalized().toRotationMatrix();
  T.translation() = Eigen::Map<const Eigen::Vector3d>(x);
  return T;
}

/// W with Wᵀ W = Σ⁻¹ (so that W r has unit covariance).
Eigen::Matrix2d whitening(const Eigen::Matrix2d& covariance) {
  const Eigen::Matrix2d L = Eigen::LLT<Eigen::Matrix2d>(covariance.inverse()).matrixL();
  return L.transpose();
}

/// The whitened reprojection residuals (8) of a sighting's corners, for a vehicle at (R_G_V, t_G_V) and a
/// target with parameters `target` (t, q).
struct SightingModel {
  Eigen::Matrix3d K;
  Eigen::Matrix3d R_C_V;
  Eigen::Vector3d t_C_V;
  std::array<Eigen::Vector3d, 4> corners_T;
  std::array<Eigen::Vector2d, 4> pixels_px;
  std::array<Eigen::Matrix2d, 4> whitening;

  explicit SightingModel(const GraphSighting& s) : corners_T(s.corners_T), pixels_px(s.pixels_px) {
    K = s.camera.K;
    const Pose T_C_V = s.camera.T_V_C.inverse();
    R_C_V = T_C_V.linear();
    t_C_V = T_C_V.translation();
    for (int i = 0; i < 4; ++i) whitening[i] = mapping::whitening(s.covariances_px2[i]);
  }

  template <typename T>
  bool residuals(const Eigen::Matrix<T, 3, 3>& R_G_V, const Eigen::Matrix<T, 3, 1>& t_G_V, const T* target,
                 T* out) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t_G_T(target);
    const Eigen::Map<const Eigen::Quaternion<T>> q_G_T(target + 3);
    for (int i = 0; i < 4; ++i) {
      const Eigen::Matrix<T, 3, 1> p_G = q_G_T * corners_T[i].cast<T>() + t_G_T;
      const Eigen::Matrix<T, 3, 1> p_V = R_G_V.transpose() * (p_G - t_G_V);
      const Eigen::Matrix<T, 3, 1> p_C = R_C_V.cast<T>() * p_V + t_C_V.cast<T>();
      if (!(p_C.z() > T(1e-6))) return false;
      const Eigen::Matrix<T, 3, 1> h = K.cast<T>() * p_C;
      const Eigen::Matrix<T, 2, 1> r(h.x() / h.z() - T(pixels_px[i].x()), h.y() / h.z() - T(pixels_px[i].y()));
      Eigen::Map<Eigen::Matrix<T, 2, 1>>(out + 2 * i) = whitening[i].cast<T>() * r;
    }
    return true;
  }
};

/// A ground keyframe: (dx, dy, dyaw) about its base pose, T_G_V = (t0 + (dx, dy, 0), Rz(dyaw) R0).
struct PlanarSightingCost {
  SightingModel model;
  Eigen::Matrix3d R0;
  Eigen::Vector3d t0;
  template <typename T>
  bool operator()(const T* keyframe, const T* target, T* out) const {
    const T c = ceres::cos(keyframe[2]), s = ceres::sin(keyframe[2]);
    Eigen::Matrix<T, 3, 3> Rz;
    Rz << c, -s, T(0), s, c, T(0), T(0), T(0), T(1);
    const Eigen::Matrix<T, 3, 3> R_G_V = Rz * R0.cast<T>();
    const Eigen::Matrix<T, 3, 1> t_G_V = t0.cast<T>() + Eigen::Matrix<T, 3, 1>(keyframe[0], keyframe[1], T(0));
    return model.residuals(R_G_V, t_G_V, target, out);
  }
};

/// An air keyframe: (t, q) as a target's.
struct FullSightingCost {
  SightingModel model;
  template <typename T>
  bool operator()(const T* keyframe, const T* target, T* out) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(keyframe + 3);
    const Eigen::Matrix<T, 3, 3> R_G_V = q.toRotationMatrix();
    return model.residuals(R_G_V, Eigen::Matrix<T, 3, 1>(keyframe[0], keyframe[1], keyframe[2]), target, out);
  }
};

/// A prior on a target: W (t - t_p, log(R R_pᵀ)) with Wᵀ W = Σ_p⁻¹.
struct TargetPriorCost {
  Eigen::Vector3d t_p;
  Eigen::Quaterniond q_p;
  Matrix6 W;
  template <typename T>
  bool operator()(const T* target, T* out) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(target + 3);
    const Eigen::Quaternion<T> dq = q * q_p.conjugate().cast<T>();
    const T wxyz[4] = {dq.w(), dq.x(), dq.y(), dq.z()};
    Eigen::Matrix<T, 6, 1> e;
    for (int i = 0; i < 3; ++i) e(i) = target[i] - T(t_p(i));
    T angle_axis[3];
    ceres::QuaternionToAngleAxis(wxyz, angle_axis);
    for (int i = 0; i < 3; ++i) e(3 + i) = angle_axis[i];
    Eigen::Map<Eigen::Matrix<T, 6, 1>>{out} = W.cast<T>() * e;
    return true;
  }
};

}  // namespace

GraphResult PoseGraph::optimise(const std::map<std::uint64_t, GraphTarget>& targets) {
  const auto start = std::chrono::steady_clock::now();
  GraphResult result;
  bool anchored = false;
  for (const auto& [id, target] : targets) anchored = anchored || target.fixed || target.prior.has_value();
  if (!anchored) {
    result.message = "no fixed target and no prior: the graph has no anchor";
    return result;
  }

  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  LeftPoseManifold pose_manifold;
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();

  std::map<std::uint64_t, std::array<double, kPoseAmbient>> target_parameters;
  std::map<std::uint64_t, int> sighting_counts;
  const auto targetBlock = [&](std::uint64_t id, const GraphTarget& target) {
    auto [it, inserted] = target_parameters.try_emplace(id);
    double* x = it->second.data();
    if (inserted) {
      poseToParameters(target.T_G_T, x);
      problem.AddParameterBlock(x, kPoseAmbient, &pose_manifold);
      if (target.fixed) problem.SetParameterBlockConstant(x);
      ordering->AddElementToGroup(x, 1);
    }
    return x;
  };

  const int keyframe_size = options_.planar ? 3 : kPoseAmbient;
  std::vector<std::vector<double>> keyframe_parameters(keyframes_.size());
  std::vector<ceres::ResidualBlockId> corner_blocks;
  for (std::size_t k = 0; k < keyframes_.size(); ++k) {
    const Keyframe& keyframe = keyframes_[k];
    std::vector<double>& x = keyframe_parameters[k];
    for (const GraphSighting& s : keyframe.sightings) {
      const auto target = targets.find(s.target_id);
      if (target == targets.end()) continue;
      double* target_x = targetBlock(s.target_id, target->second);
      if (x.empty()) {
        x.assign(static_cast<std::size_t>(keyframe_size), 0.0);
        if (options_.planar) {
          problem.AddParameterBlock(x.data(), 3);
        } else {
          poseToParameters(keyframe.T_G_V, x.data());
          problem.AddParameterBlock(x.data(), kPoseAmbient, &pose_manifold);
        }
        ordering->AddElementToGroup(x.data(), 0);
      }
      ceres::CostFunction* cost = nullptr;
      if (options_.planar) {
        cost = new ceres::AutoDiffCostFunction<PlanarSightingCost, 8, 3, kPoseAmbient>(new PlanarSightingCost{
            SightingModel(s), keyframe.T_G_V.linear(), keyframe.T_G_V.translation()});
      } else {
        cost = new ceres::AutoDiffCostFunction<FullSightingCost, 8, kPoseAmbient, kPoseAmbient>(
            new FullSightingCost{SightingModel(s)});
      }
      corner_blocks.push_back(
          problem.AddResidualBlock(cost, new ceres::CauchyLoss(options_.robust_scale), x.data(), target_x));
      ++sighting_counts[s.target_id];
    }
  }
  result.sightings = corner_blocks.size();
  for (const auto& [id, target] : targets) {
    if (!target.prior || target.fixed) continue;
    double* x = targetBlock(id, target);
    const Matrix6 information = target.prior->covariance.inverse();
    const Matrix6 L = Eigen::LLT<Matrix6>(0.5 * (information + information.transpose())).matrixL();
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<TargetPriorCost, 6, kPoseAmbient>(new TargetPriorCost{
            target.prior->T_G_T.translation(), Eigen::Quaterniond(target.prior->T_G_T.linear()), L.transpose()}),
        nullptr, x);
  }
  for (const auto& x : keyframe_parameters) result.keyframes += !x.empty();

  ceres::Solver::Options solver;
  solver.max_num_iterations = options_.max_iterations;
  solver.num_threads = 1;
  std::size_t free_targets = 0;
  for (auto& [id, x] : target_parameters) free_targets += !problem.IsParameterBlockConstant(x.data());
  solver.linear_solver_type = free_targets <= 300 ? ceres::DENSE_SCHUR : ceres::SPARSE_SCHUR;
  solver.linear_solver_ordering = ordering;
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  result.iterations = static_cast<int>(summary.iterations.size());
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  result.message = summary.BriefReport();
  if (!summary.IsSolutionUsable()) return result;

  // The scale of the covariance: the raw (unrobustified) χ² of the corners per residual.
  ceres::Problem::EvaluateOptions evaluate;
  evaluate.residual_blocks = corner_blocks;
  evaluate.apply_loss_function = false;
  double raw_cost = 0;
  problem.Evaluate(evaluate, &raw_cost, nullptr, nullptr, nullptr);
  result.chi2_per_residual = corner_blocks.empty() ? 0 : 2 * raw_cost / (8.0 * static_cast<double>(corner_blocks.size()));
  const double scale = std::max(1.0, result.chi2_per_residual);

  ceres::Covariance::Options covariance_options;
  covariance_options.algorithm_type = ceres::SPARSE_QR;
  covariance_options.sparse_linear_algebra_library_type =
      ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE) ? ceres::SUITE_SPARSE
                                                                            : ceres::EIGEN_SPARSE;
  covariance_options.num_threads = 1;
  ceres::Covariance covariance(covariance_options);
  std::vector<std::pair<const double*, const double*>> blocks;
  for (auto& [id, x] : target_parameters)
    if (!problem.IsParameterBlockConstant(x.data())) blocks.emplace_back(x.data(), x.data());
  if (!covariance.Compute(blocks, &problem)) {
    result.message += "; the targets' covariance could not be computed (the graph is rank deficient)";
    return result;
  }

  for (std::size_t k = 0; k < keyframes_.size(); ++k) {
    const std::vector<double>& x = keyframe_parameters[k];
    if (x.empty()) continue;
    Keyframe& keyframe = keyframes_[k];
    if (options_.planar) {
      Vector6 delta = Vector6::Zero();
      delta << x[0], x[1], 0, 0, 0, x[2];
      keyframe.T_G_V = applyPerturbation(delta, keyframe.T_G_V);
    } else {
      keyframe.T_G_V = poseFromParameters(x.data());
    }
  }
  for (auto& [id, x] : target_parameters) {
    if (problem.IsParameterBlockConstant(x.data())) continue;
    OptimisedTarget out;
    out.T_G_T = poseFromParameters(x.data());
    Eigen::Matrix<double, 6, 6, Eigen::RowMajor> C;
    covariance.GetCovarianceBlockInTangentSpace(x.data(), x.data(), C.data());
    const auto count = sighting_counts.find(id);
    out.sightings = count == sighting_counts.end() ? 0 : count->second;
    const double correlation = options_.correlated_sightings ? std::max(1, out.sightings) : 1;
    out.covariance = scale * correlation * 0.5 * (C + C.transpose());
    result.targets.emplace(id, out);
  }
  result.ok = true;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace daisy::mapping
