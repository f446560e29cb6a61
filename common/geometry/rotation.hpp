#pragma once
/// Small rotation helpers: exponential map, yaw about z, unit quaternions with q0 >= 0.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace daisy::geometry {

/// Skew-symmetric matrix [v]x with [v]x w = v x w.
inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

/// Rotation exp([w]x) (Rodrigues).
inline Eigen::Matrix3d expSO3(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-12) return Eigen::Matrix3d::Identity() + skew(w);
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

/// Rotation vector of R (log map), angle in [0, pi].
inline Eigen::Vector3d logSO3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

/// Rotation angle of R (rad).
inline double rotationAngle(const Eigen::Matrix3d& R) {
  return std::abs(Eigen::AngleAxisd(R).angle());
}

/// Rotation by `yaw` about the z axis.
inline Eigen::Matrix3d yawRotation(double yaw) {
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

/// Heading of R's x axis projected on the xy-plane (rad).
inline double yawOf(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

/// Nearest rotation to a 3x3 matrix (polar decomposition).
Eigen::Matrix3d nearestRotation(const Eigen::Matrix3d& M);

/// Unit quaternion of R with non-negative scalar part (UAV paper eqs. (34)-(37)).
inline Eigen::Quaterniond unitQuaternion(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return q;
}

}  // namespace daisy::geometry
