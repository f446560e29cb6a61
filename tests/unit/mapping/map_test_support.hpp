#pragma once
/// Poses and covariances the mapping tests build their targets from.

#include <Eigen/Geometry>
#include <cmath>

#include "mapping/map_record.hpp"

namespace daisy::mapping::testing {

/// A target at `position` facing down (its z along -z of G), as the greenhouse's overhead tags hang.
inline Pose faceDown(const Eigen::Vector3d& position) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T.translation() = position;
  return T;
}

/// σ_t on each position axis (m), σ_r on each rotation axis (rad), uncorrelated.
inline Matrix6 diagonalCovariance(double sigma_t, double sigma_r) {
  Vector6 d;
  d << sigma_t * sigma_t, sigma_t * sigma_t, sigma_t * sigma_t, sigma_r * sigma_r, sigma_r * sigma_r, sigma_r * sigma_r;
  return d.asDiagonal();
}

}  // namespace daisy::mapping::testing
