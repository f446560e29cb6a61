#pragma once
/// Error metrics of a run against truth: position and heading errors, RMSE, percentiles. Plain math on
/// Eigen types; no I/O.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <vector>

namespace daisy::tools {

/// Heading (rotation about G's z) of a rotation R_G_V, radians in (-pi, pi]: atan2(R(1,0), R(0,0)).
double yawOf(const Eigen::Quaterniond& q_G_V);

/// a - b wrapped to (-pi, pi].
double wrapAngle(double angle_rad);

/// Angle of the rotation between a and b (radians, 0..pi).
double rotationAngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

/// Root mean square of `values`; nullopt when empty.
std::optional<double> rms(const std::vector<double>& values);

/// Nearest-rank percentile (p in 0..100) of `values`; nullopt when empty. p50 of {1,2,3,4} is 2.
std::optional<double> percentile(std::vector<double> values, double p);

/// Largest value; nullopt when empty.
std::optional<double> maxOf(const std::vector<double>& values);

}  // namespace daisy::tools
