// Coloured rectangle detector on long rendered BGR sequences (label `accuracy`: normal build only).
// Each test prints what it measured; robustness bounds are the measured value with a margin.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>

#include "vision/detector_evaluation.hpp"
#include "vision/rectangle_detector.hpp"
#include "vision/renderer.hpp"

namespace daisy::vision {
namespace {

geometry::CameraModel vgaCamera() {
  geometry::CameraModel camera;
  camera.width_px = 640;
  camera.height_px = 480;
  camera.fx = camera.fy = 600;
  camera.cx = 319.5;
  camera.cy = 239.5;
  return camera;
}

void print(const std::string& name, const DetectionScore& s) {
  std::printf("[measured] %-34s frames %d expected %d matched %d rate %.4f false %d rmse %.4f px max %.3f px "
              "covariance consistency %.2f\n",
              name.c_str(), s.frames, s.expected, s.matched, s.detectionRate(), s.false_detections,
              s.cornerRmsePx(), s.max_error_px, s.covarianceConsistency());
}

DetectionScore run(const geometry::CameraModel& camera, const RenderOptions& options, int frames,
                   std::uint64_t seed, double min_side_px) {
  RectangleDetector detector;
  TargetLayoutParams layout;
  layout.family = scenario::TargetFamily::kRectangle;
  layout.min_side_px = min_side_px;
  layout.max_side_px = 100;
  DetectionScore score;
  for (const RenderedFrame& frame : renderRandomFrames(camera, layout, options, frames, seed))
    scoreFrame(frame, detector.detect(frame.image, camera), score, min_side_px);
  return score;
}

RenderOptions bgr(double sigma) {
  RenderOptions options;
  options.format = PixelFormat::kBgr8;
  options.intensity_sigma = sigma;
  return options;
}

TEST(RectangleAccuracy, RateAndCornerRmseAtSigma3) {
  const DetectionScore score = run(vgaCamera(), bgr(3.0), 250, 201, 30);
  print("rectangles sigma 3, side 30..100", score);
  EXPECT_GE(score.expected, 900);
  EXPECT_GE(score.detectionRate(), 0.99);
  EXPECT_EQ(score.false_detections, 0);
  EXPECT_LE(score.cornerRmsePx(), 0.25);
  EXPECT_GT(score.covarianceConsistency(), 0.5);
  EXPECT_LT(score.covarianceConsistency(), 2.0);
}

TEST(RectangleAccuracy, NoFalseDetectionsOnBackgroundOnlyAtSigma8) {
  RectangleDetector detector;
  const geometry::CameraModel camera = vgaCamera();
  std::mt19937_64 rng(202);
  std::uniform_real_distribution<double> offset(-20.0, 20.0);
  int detections = 0;
  for (BackgroundKind background : {BackgroundKind::kCeiling, BackgroundKind::kSky}) {
    RenderOptions options = bgr(8.0);
    options.background = background;
    options.seed = 202;
    Renderer renderer({}, options);
    for (int i = 0; i < 500; ++i) {
      geometry::Pose T_G_C = geometry::Pose::Identity();
      T_G_C.translation() = Eigen::Vector3d(offset(rng), offset(rng), 0);
      detections += static_cast<int>(
          detector.detect(renderer.render(camera, T_G_C, static_cast<std::uint64_t>(i)).image, camera).detections.size());
    }
  }
  std::printf("[measured] rectangles, background only, sigma 8, 1000 frames: %d detections\n", detections);
  EXPECT_EQ(detections, 0);
}

TEST(RectangleRobustness, BlurExposureDistortion) {
  struct Case {
    std::string name;
    RenderOptions options;
    geometry::CameraModel camera;
    double max_rmse_px;
  };
  std::vector<Case> cases;
  {
    Case c{"blur 1.5 px", bgr(3.0), vgaCamera(), 0.2};  // measured 0.157 px
    c.options.blur_sigma_px = 1.5;
    cases.push_back(c);
  }
  {
    Case c{"exposure gain 0.4", bgr(3.0), vgaCamera(), 0.12};  // measured 0.083 px
    c.options.exposure_gain = 0.4;
    cases.push_back(c);
  }
  {
    Case c{"distortion k1 -0.28 k2 0.09", bgr(3.0), vgaCamera(), 0.1};  // measured 0.059 px
    c.camera.distortion = {-0.28, 0.09, 0.001, -0.0005, 0.0};
    cases.push_back(c);
  }
  for (const Case& c : cases) {
    const DetectionScore score = run(c.camera, c.options, 100, 203, 30);
    print("rectangles " + c.name, score);
    EXPECT_GE(score.detectionRate(), 0.99) << c.name;
    EXPECT_EQ(score.false_detections, 0) << c.name;
    EXPECT_LE(score.cornerRmsePx(), c.max_rmse_px) << c.name;
  }
}

}  // namespace
}  // namespace daisy::vision
