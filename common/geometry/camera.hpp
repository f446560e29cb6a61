#pragma once
/// Pinhole camera with OpenCV's five-parameter radial-tangential distortion.
/// Frames: camera optical frame (x right, y down, z along the optical axis); pixels with `_px`.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <optional>

namespace daisy::geometry {

/// Rigid transform T_a_b: p_a = T_a_b * p_b.
using Pose = Eigen::Isometry3d;

/// Intrinsics and distortion of one camera. Distortion is OpenCV's (k1, k2, p1, p2, k3).
struct CameraModel {
  int width_px = 0;
  int height_px = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::array<double, 5> distortion{0, 0, 0, 0, 0};

  /// The intrinsic matrix A (the papers' A, OpenCV's K).
  Eigen::Matrix3d K() const;
  /// True when fx, fy > 0, all values finite and the size positive.
  bool isValid() const;
  /// True when any distortion coefficient is non-zero.
  bool hasDistortion() const;

  /// Pixel of a point in the camera frame, distortion applied; nullopt when z <= 0.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_C) const;
  /// Applies distortion to normalized coordinates (x/z, y/z).
  Eigen::Vector2d distort(const Eigen::Vector2d& normalized) const;
  /// Inverts `distort` by fixed-point iteration (as OpenCV's undistortPoints does).
  Eigen::Vector2d undistort(const Eigen::Vector2d& distorted_normalized) const;
  /// Normalized, undistorted coordinates (x/z, y/z) of a pixel.
  Eigen::Vector2d normalize(const Eigen::Vector2d& pixel_px) const;
  /// Pixel of undistorted normalized coordinates, distortion applied.
  Eigen::Vector2d pixelOf(const Eigen::Vector2d& normalized) const;
};

}  // namespace daisy::geometry
