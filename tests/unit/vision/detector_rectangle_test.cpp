// Coloured rectangle detector: bad input, ids from colour, corner order, accuracy on a few frames.
#include <gtest/gtest.h>

#include <limits>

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

TargetLayoutParams rectangleLayout() {
  TargetLayoutParams layout;
  layout.family = scenario::TargetFamily::kRectangle;
  layout.min_side_px = 30;
  layout.max_side_px = 100;
  return layout;
}

RenderOptions bgr(double sigma) {
  RenderOptions options;
  options.format = PixelFormat::kBgr8;
  options.intensity_sigma = sigma;
  return options;
}

TEST(RectangleDetector, RejectsBadInput) {
  RectangleDetector detector;
  EXPECT_EQ(detector.detect(cv::Mat(), vgaCamera()).status, DetectionStatus::kEmptyImage);
  const DetectionResult grey = detector.detect(cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)), vgaCamera());
  EXPECT_EQ(grey.status, DetectionStatus::kWrongImageType);
  EXPECT_EQ(grey.reason, "wrong image type: expected 8-bit with 3 channel(s), got CV_8UC1");
  EXPECT_EQ(detector.detect(cv::Mat(480, 640, CV_16UC3, cv::Scalar::all(0)), vgaCamera()).status,
            DetectionStatus::kWrongImageType);
  geometry::CameraModel tiny = vgaCamera();
  tiny.width_px = tiny.height_px = 1;
  EXPECT_EQ(detector.detect(cv::Mat(1, 1, CV_8UC3, cv::Scalar::all(0)), tiny).status,
            DetectionStatus::kImageTooSmall);
  geometry::CameraModel nan = vgaCamera();
  nan.cy = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(detector.detect(cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(0)), nan).status,
            DetectionStatus::kInvalidCamera);
}

TEST(RectangleDetector, DefaultPaletteIsTheScenarioColours) {
  const auto palette = defaultRectanglePalette();
  ASSERT_EQ(palette.size(), 7u);
  EXPECT_EQ(palette[0].id, rectangleId(scenario::Colour::kRed));
  EXPECT_EQ(palette[0].rgb, scenario::colourRgb(scenario::Colour::kRed));
  EXPECT_EQ(palette[6].rgb, scenario::colourRgb(scenario::Colour::kOrange));
}

TEST(RectangleDetector, FindsEveryRectangleWithItsColourAndCorners) {
  RectangleDetector detector;
  const geometry::CameraModel camera = vgaCamera();
  DetectionScore score;
  for (const RenderedFrame& frame : renderRandomFrames(camera, rectangleLayout(), bgr(3.0), 6, 21)) {
    const DetectionResult result = detector.detect(frame.image, camera);
    ASSERT_TRUE(result.ok()) << result.reason;
    for (const TargetDetection& d : result.detections) {
      EXPECT_EQ(d.family, TargetFamily::kRectangle);
      EXPECT_TRUE(d.rotation_ambiguous);
      EXPECT_TRUE(d.refined);
      // Edge 0 -> 1 is a long edge (the target's x, its 2:1 width).
      EXPECT_GT((d.corners_px[1] - d.corners_px[0]).norm(), (d.corners_px[2] - d.corners_px[1]).norm());
    }
    scoreFrame(frame, result, score);
  }
  EXPECT_GE(score.expected, 20);
  EXPECT_EQ(score.matched, score.expected);
  EXPECT_EQ(score.false_detections, 0);
  EXPECT_LT(score.max_error_px, 0.5);
  EXPECT_LT(score.cornerRmsePx(), 0.15);
}

TEST(RectangleDetector, FindsNothingOnGreyOrSkyBackground) {
  RectangleDetector detector;
  const geometry::CameraModel camera = vgaCamera();
  for (BackgroundKind background : {BackgroundKind::kCeiling, BackgroundKind::kSky}) {
    RenderOptions options = bgr(8.0);
    options.background = background;
    Renderer renderer({}, options);
    for (int i = 0; i < 5; ++i) {
      geometry::Pose T_G_C = geometry::Pose::Identity();
      T_G_C.translation().x() = 3.0 * i;
      EXPECT_TRUE(detector.detect(renderer.render(camera, T_G_C, static_cast<std::uint64_t>(i)).image, camera)
                      .detections.empty());
    }
  }
}

}  // namespace
}  // namespace daisy::vision
