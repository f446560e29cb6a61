#pragma once
/// The corners s_i of a planar target in its own frame (DESIGN.md's target convention: xy the target
/// plane, origin at its centre, z out of the printed face; corner 0 at (-w/2, h/2), then clockwise as
/// seen from the front). The one definition every detector, estimator and renderer uses.

#include <Eigen/Core>
#include <array>

#include "geometry/homography.hpp"

namespace daisy::geometry {

/// s_i of a w x h target (m): (-w/2, h/2, 0), (w/2, h/2, 0), (w/2, -h/2, 0), (-w/2, -h/2, 0).
inline std::array<Eigen::Vector3d, 4> targetCorners(double width_m, double height_m) {
  const double x = width_m / 2, y = height_m / 2;
  return {Eigen::Vector3d(-x, y, 0), Eigen::Vector3d(x, y, 0), Eigen::Vector3d(x, -y, 0),
          Eigen::Vector3d(-x, -y, 0)};
}

/// Corners s_i on the target plane: their (x, y).
inline Points2 planeCorners(const std::array<Eigen::Vector3d, 4>& corners_T) {
  Points2 out;
  for (const auto& s : corners_T) out.push_back(s.head<2>());
  return out;
}

/// The corners of a w x h target on its plane (x, y).
inline Points2 planeCorners(double width_m, double height_m) {
  return planeCorners(targetCorners(width_m, height_m));
}

}  // namespace daisy::geometry
