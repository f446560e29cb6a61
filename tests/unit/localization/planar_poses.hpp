#pragma once
// Planar poses and covariances for the localization tests: a ground vehicle at (x, y) turned by yaw, and
// a covariance over its free axes x, y, yaw (zero elsewhere, as planarCovariance leaves it).
#include "geometry/rotation.hpp"
#include "localization/pose_jacobians.hpp"

namespace daisy::localization::testing {

inline Pose planarPoseAt(double x, double y, double yaw) {
  Pose T = Pose::Identity();
  T.linear() = geometry::yawRotation(yaw);
  T.translation() = Eigen::Vector3d(x, y, 0);
  return T;
}

inline Matrix6 planarCovarianceOf(double sigma_xy, double sigma_yaw) {
  Matrix6 C = Matrix6::Zero();
  C(0, 0) = C(1, 1) = sigma_xy * sigma_xy;
  C(5, 5) = sigma_yaw * sigma_yaw;
  return C;
}

}  // namespace daisy::localization::testing
