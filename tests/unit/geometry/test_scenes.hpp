#pragma once
// Random synthetic scenes with known truth for the geometry tests, and χ² bounds for NEES checks.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "geometry/camera.hpp"
#include "geometry/homography.hpp"
#include "geometry/rotation.hpp"

namespace daisy::geometry::testing {

inline Eigen::Vector3d randomUnitVector(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
}

inline double uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

/// Rotation whose angle is uniform in [0, max_angle] about a random axis.
inline Eigen::Matrix3d randomRotation(std::mt19937& rng, double max_angle) {
  return expSO3(uniform(rng, 0, max_angle) * randomUnitVector(rng));
}

/// Intrinsics of a 640x480 camera with focal length 400-1200 px and a principal point near the centre.
inline Eigen::Matrix3d randomIntrinsics(std::mt19937& rng) {
  const double f = uniform(rng, 400, 1200);
  Eigen::Matrix3d K;
  K << f * uniform(rng, 0.95, 1.05), 0, uniform(rng, 300, 340), 0, f, uniform(rng, 220, 260), 0, 0, 1;
  return K;
}

/// Pose T_T_C of a camera looking at the target plane z = 0 of frame T from distance `distance`, its optical
/// axis within `max_tilt` of the plane's normal, aimed near the target's centre, rolled at random.
inline Pose randomCameraFacingPlane(std::mt19937& rng, double distance, double max_tilt) {
  // Camera z axis points toward the plane: down the target's -z when the camera is on the +z side.
  const Eigen::Matrix3d roll = expSO3(uniform(rng, -M_PI, M_PI) * Eigen::Vector3d::UnitZ());
  Eigen::Matrix3d R_T_C;
  R_T_C = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix() * roll;  // looking down -z
  const Eigen::Vector3d tilt_axis(uniform(rng, -1, 1), uniform(rng, -1, 1), 0);
  R_T_C = expSO3(uniform(rng, 0, max_tilt) * tilt_axis.normalized()) * R_T_C;
  const Eigen::Vector3d aim(uniform(rng, -0.1, 0.1), uniform(rng, -0.1, 0.1), 0);
  Pose T_T_C = Pose::Identity();
  T_T_C.linear() = R_T_C;
  T_T_C.translation() = aim - distance * R_T_C.col(2);
  return T_T_C;
}

/// Pixel of a point in the camera frame (pinhole, no distortion).
inline Eigen::Vector2d projectPinhole(const Eigen::Matrix3d& K, const Eigen::Vector3d& p_C) {
  return (K * p_C).hnormalized();
}

/// Whether every pixel is inside a 640x480 image with a margin.
inline bool insideImage(const Points2& pixels, double margin = 5) {
  for (const auto& p : pixels)
    if (p.x() < margin || p.y() < margin || p.x() > 640 - margin || p.y() > 480 - margin) return false;
  return true;
}

/// Square target corners of side `size` in the target plane, in DESIGN.md's order.
inline Points3 squareCorners(double size) {
  const double h = size / 2;
  return {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
}

/// Smallest distance between two of the pixels: how large a target appears.
inline double smallestSeparation(const Points2& pixels) {
  double smallest = 1e300;
  for (size_t i = 0; i < pixels.size(); ++i)
    for (size_t j = i + 1; j < pixels.size(); ++j) smallest = std::min(smallest, (pixels[i] - pixels[j]).norm());
  return smallest;
}

inline Points2 addNoise(const Points2& points, double sigma, std::mt19937& rng) {
  std::normal_distribution<double> noise(0, sigma);
  Points2 noisy = points;
  for (auto& p : noisy) p += Eigen::Vector2d(noise(rng), noise(rng));
  return noisy;
}

/// Two-sided 95% interval of the mean of `trials` NEES values of dimension `dim`: χ²(trials·dim)/trials,
/// by the Wilson-Hilferty approximation of the χ² quantiles.
inline std::pair<double, double> neesBounds95(int trials, int dim) {
  const double k = static_cast<double>(trials) * dim;
  const auto quantile = [k](double z) {
    const double c = 2.0 / (9.0 * k);
    return k * std::pow(1 - c + z * std::sqrt(c), 3);
  };
  return {quantile(-1.959964) / trials, quantile(1.959964) / trials};
}

}  // namespace daisy::geometry::testing
