#pragma once
/// First-order propagation pieces of daisy's estimators. Poses are perturbed on the left in G, as
/// geometry/pose_estimation.hpp and mapping/target_map.hpp do: t <- t + δt, R <- exp([δθ]x) R, vectors
/// ordered (δt, δθ).

#include <Eigen/Core>

#include "geometry/camera.hpp"

namespace daisy::localization {

using geometry::Pose;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

/// d(pixel)/d(p_C) of an ideal pinhole camera K at p_C (z > 0): with x = p_x/z, y = p_y/z,
/// [fx/z, s/z, -(fx x + s y)/z; 0, fy/z, -fy y/z].
Eigen::Matrix<double, 2, 3> projectionJacobian(const Eigen::Matrix3d& K, const Eigen::Vector3d& p_C);

/// Jacobian of T_G_X = T_G_A T_A_X with respect to a left perturbation of T_G_A (T_A_X fixed):
/// δt_X = δt_A - [t_X - t_A]x δθ_A, δθ_X = δθ_A.
Matrix6 composeJacobian(const Pose& T_G_A, const Pose& T_G_X);

/// A camera localized by a target of known pose T_G_T from its own view of it, T_C_T (a plane pose,
/// covariance over a left perturbation in C): T_G_C = T_G_T T_C_T⁻¹. Its Jacobian with respect to that
/// perturbation (δt, δθ of T_C_T): δt_G = -R_G_C (δt + [t_C_T]x δθ), δθ_G = -R_G_C δθ. The [t_C_T]x term is
/// the lever arm: an attitude error of the view moves the camera by about the distance times the angle
/// (1° at 9 m is 16 cm).
Matrix6 cameraFromTargetJacobian(const Pose& T_G_C, const Pose& T_C_T);

/// X seen by a camera at T_G_C: T_G_X = T_G_C T_C_X. The Jacobian of T_G_X with respect to a left
/// perturbation in C of T_C_X (T_G_C fixed): R_G_C on the translations and on the rotations.
Matrix6 cameraToWorldJacobian(const Pose& T_G_C);

/// ∂pixel/∂δT_G_T of corner s (target frame) of a target at T_G_T seen by a camera at T_C_G with
/// intrinsics K: ∂pixel/∂p_C · R_C_G · [I, -[R_G_T s]x] (zero behind the camera).
Eigen::Matrix<double, 2, 6> targetPixelJacobian(const Pose& T_G_T, const Eigen::Vector3d& s, const Pose& T_C_G,
                                                const Eigen::Matrix3d& K);

/// The pixel covariance (px²) that the uncertainty `covariance_T` of a target's pose T_G_T adds to the
/// image of its corner s (target frame) in a camera at T_C_G with intrinsics K: J Σ Jᵀ with
/// J = ∂pixel/∂p_C · R_C_G · [I, -[R_G_T s]x]. Zero when the corner is behind the camera.
Eigen::Matrix2d targetPixelCovariance(const Matrix6& covariance_T, const Pose& T_G_T,
                                      const Eigen::Vector3d& s, const Pose& T_C_G, const Eigen::Matrix3d& K);

/// The covariance a planar (x, y, yaw) estimate has: the rows and columns of z, roll and pitch zeroed.
Matrix6 planarCovariance(const Matrix6& covariance);

/// (M + Mᵀ) / 2.
inline Matrix6 symmetric(const Matrix6& M) { return 0.5 * (M + M.transpose()); }

}  // namespace daisy::localization
