#include "localization/pose_jacobians.hpp"

#include <array>

#include "geometry/rotation.hpp"

namespace daisy::localization {

Eigen::Matrix<double, 2, 3> projectionJacobian(const Eigen::Matrix3d& K, const Eigen::Vector3d& p_C) {
  const double iz = 1.0 / p_C.z();
  const double x = p_C.x() * iz, y = p_C.y() * iz;
  Eigen::Matrix<double, 2, 3> J;
  J << K(0, 0) * iz, K(0, 1) * iz, -(K(0, 0) * x + K(0, 1) * y) * iz, 0, K(1, 1) * iz, -K(1, 1) * y * iz;
  return J;
}

Matrix6 composeJacobian(const Pose& T_G_A, const Pose& T_G_X) {
  Matrix6 J = Matrix6::Identity();
  J.topRightCorner<3, 3>() = -geometry::skew(T_G_X.translation() - T_G_A.translation());
  return J;
}

Matrix6 cameraFromTargetJacobian(const Pose& T_G_C, const Pose& T_C_T) {
  const Eigen::Matrix3d& R = T_G_C.linear();
  Matrix6 J = Matrix6::Zero();
  J.topLeftCorner<3, 3>() = -R;
  J.topRightCorner<3, 3>() = -R * geometry::skew(T_C_T.translation());
  J.bottomRightCorner<3, 3>() = -R;
  return J;
}

Matrix6 cameraToWorldJacobian(const Pose& T_G_C) {
  Matrix6 J = Matrix6::Zero();
  J.topLeftCorner<3, 3>() = T_G_C.linear();
  J.bottomRightCorner<3, 3>() = T_G_C.linear();
  return J;
}

Eigen::Matrix<double, 2, 6> targetPixelJacobian(const Pose& T_G_T, const Eigen::Vector3d& s, const Pose& T_C_G,
                                                const Eigen::Matrix3d& K) {
  const Eigen::Vector3d p_C = T_C_G * (T_G_T * s);
  if (!(p_C.z() > 0)) return Eigen::Matrix<double, 2, 6>::Zero();
  Eigen::Matrix<double, 3, 6> dp_G;
  dp_G.leftCols<3>() = Eigen::Matrix3d::Identity();
  dp_G.rightCols<3>() = -geometry::skew(T_G_T.linear() * s);
  return projectionJacobian(K, p_C) * T_C_G.linear() * dp_G;
}

Eigen::Matrix2d targetPixelCovariance(const Matrix6& covariance_T, const Pose& T_G_T,
                                      const Eigen::Vector3d& s, const Pose& T_C_G, const Eigen::Matrix3d& K) {
  if (covariance_T.isZero(0)) return Eigen::Matrix2d::Zero();
  const Eigen::Matrix<double, 2, 6> J = targetPixelJacobian(T_G_T, s, T_C_G, K);
  return J * covariance_T * J.transpose();
}

Matrix6 planarCovariance(const Matrix6& M) {
  Matrix6 out = Matrix6::Zero();
  const std::array<int, 3> free = {0, 1, 5};
  for (int i : free)
    for (int j : free) out(i, j) = M(i, j);
  return out;
}

}  // namespace daisy::localization
