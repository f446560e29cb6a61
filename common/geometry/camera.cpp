#include "geometry/camera.hpp"

#include <cmath>

namespace daisy::geometry {

Eigen::Matrix3d CameraModel::K() const {
  Eigen::Matrix3d K;
  K << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return K;
}

bool CameraModel::isValid() const {
  bool finite = std::isfinite(fx) && std::isfinite(fy) && std::isfinite(cx) && std::isfinite(cy);
  for (double d : distortion) finite = finite && std::isfinite(d);
  return finite && fx > 0 && fy > 0 && width_px > 0 && height_px > 0;
}

bool CameraModel::hasDistortion() const {
  for (double d : distortion)
    if (d != 0.0) return true;
  return false;
}

std::optional<Eigen::Vector2d> CameraModel::project(const Eigen::Vector3d& p_C) const {
  if (!(p_C.z() > 0)) return std::nullopt;
  return pixelOf(p_C.head<2>() / p_C.z());
}

Eigen::Vector2d CameraModel::distort(const Eigen::Vector2d& n) const {
  const double k1 = distortion[0], k2 = distortion[1], p1 = distortion[2], p2 = distortion[3],
               k3 = distortion[4];
  const double x = n.x(), y = n.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
          y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}

Eigen::Vector2d CameraModel::undistort(const Eigen::Vector2d& d) const {
  if (!hasDistortion()) return d;
  // Fixed-point iteration n <- (d - tangential(n)) / radial(n), as in OpenCV's cvUndistortPoints.
  Eigen::Vector2d n = d;
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector2d error = distort(n) - d;
    if (error.squaredNorm() < 1e-24) break;
    const double k1 = distortion[0], k2 = distortion[1], p1 = distortion[2], p2 = distortion[3],
                 k3 = distortion[4];
    const double x = n.x(), y = n.y();
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dx = 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    const double dy = p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    n = {(d.x() - dx) / radial, (d.y() - dy) / radial};
  }
  return n;
}

Eigen::Vector2d CameraModel::normalize(const Eigen::Vector2d& pixel_px) const {
  return undistort({(pixel_px.x() - cx) / fx, (pixel_px.y() - cy) / fy});
}

Eigen::Vector2d CameraModel::pixelOf(const Eigen::Vector2d& normalized) const {
  const Eigen::Vector2d d = distort(normalized);
  return {fx * d.x() + cx, fy * d.y() + cy};
}

}  // namespace daisy::geometry
