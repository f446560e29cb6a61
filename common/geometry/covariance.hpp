#pragma once
/// First-order propagation of input noise through any estimate: Σ_y = J Σ_x Jᵀ with J = ∂f/∂x by
/// central differences. Used for estimates without a closed-form Jacobian (homography decompositions,
/// the papers' relations); least-squares estimates carry (Jᵀ W J)⁻¹ directly.

#include <Eigen/Core>

namespace daisy::geometry {

/// Covariance of f(x) for x with covariance `input_covariance`. `f` maps an Eigen::VectorXd to an
/// Eigen::VectorXd of fixed length; `step` is the central-difference step in units of x.
template <typename Function>
Eigen::MatrixXd propagateCovariance(const Function& f, const Eigen::VectorXd& x,
                                    const Eigen::MatrixXd& input_covariance, double step = 1e-6) {
  const Eigen::VectorXd y0 = f(x);
  Eigen::MatrixXd J(y0.size(), x.size());
  Eigen::VectorXd probe = x;
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    probe(k) = x(k) + step;
    const Eigen::VectorXd plus = f(probe);
    probe(k) = x(k) - step;
    const Eigen::VectorXd minus = f(probe);
    probe(k) = x(k);
    J.col(k) = (plus - minus) / (2 * step);
  }
  return J * input_covariance * J.transpose();
}

}  // namespace daisy::geometry
