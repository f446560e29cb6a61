#include "geometry/camera.hpp"

#include <gtest/gtest.h>

#include <limits>

using daisy::geometry::CameraModel;

namespace {
CameraModel distortedCamera() {
  CameraModel camera;
  camera.width_px = 640;
  camera.height_px = 480;
  camera.fx = 600;
  camera.fy = 610;
  camera.cx = 320;
  camera.cy = 240;
  camera.distortion = {-0.28, 0.09, 0.001, -0.0005, -0.01};
  return camera;
}
}  // namespace

TEST(CameraModel, ProjectsPointsInFrontOnly) {
  CameraModel camera = distortedCamera();
  camera.distortion = {0, 0, 0, 0, 0};
  const auto pixel = camera.project({0.1, -0.2, 2.0});
  ASSERT_TRUE(pixel.has_value());
  EXPECT_NEAR(pixel->x(), 320 + 600 * 0.05, 1e-12);
  EXPECT_NEAR(pixel->y(), 240 - 610 * 0.1, 1e-12);
  EXPECT_FALSE(camera.project({0.1, 0.1, -1.0}).has_value());
  EXPECT_FALSE(camera.project({0.1, 0.1, 0.0}).has_value());
}

TEST(CameraModel, UndistortInvertsDistortAcrossTheImage) {
  const CameraModel camera = distortedCamera();
  for (double u = 0; u <= 640; u += 80) {
    for (double v = 0; v <= 480; v += 60) {
      const Eigen::Vector2d n = camera.normalize({u, v});
      const Eigen::Vector2d back = camera.pixelOf(n);
      EXPECT_NEAR(back.x(), u, 1e-6);
      EXPECT_NEAR(back.y(), v, 1e-6);
    }
  }
}

TEST(CameraModel, RejectsNonFiniteOrNonPositiveIntrinsics) {
  CameraModel camera = distortedCamera();
  EXPECT_TRUE(camera.isValid());
  camera.fx = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(camera.isValid());
  camera = distortedCamera();
  camera.fy = -1;
  EXPECT_FALSE(camera.isValid());
  camera = distortedCamera();
  camera.width_px = 0;
  EXPECT_FALSE(camera.isValid());
}
