// AprilTag detector: bad input, ids, corner order and accuracy on a few rendered frames (both backends).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "vision/apriltag_detector.hpp"
#include "vision/detector_evaluation.hpp"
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

TEST(AprilTagDetector, RejectsEmptyImage) {
  AprilTagDetector detector;
  const DetectionResult result = detector.detect(cv::Mat(), vgaCamera());
  EXPECT_EQ(result.status, DetectionStatus::kEmptyImage);
  EXPECT_EQ(result.reason, "empty image: the image has no pixels");
  EXPECT_TRUE(result.detections.empty());
}

TEST(AprilTagDetector, RejectsWrongImageTypes) {
  AprilTagDetector detector;
  for (int type : {CV_16UC1, CV_32FC1, CV_8UC2, CV_8UC4, CV_64FC3}) {
    const DetectionResult result = detector.detect(cv::Mat(480, 640, type, cv::Scalar::all(0)), vgaCamera());
    EXPECT_EQ(result.status, DetectionStatus::kWrongImageType) << cv::typeToString(type);
    EXPECT_EQ(result.reason, "wrong image type: expected 8-bit with 1 or 3 channel(s), got " + cv::typeToString(type));
  }
}

TEST(AprilTagDetector, RejectsTinyImage) {
  AprilTagDetector detector;
  geometry::CameraModel camera = vgaCamera();
  camera.width_px = camera.height_px = 1;
  const DetectionResult result = detector.detect(cv::Mat(1, 1, CV_8UC1, cv::Scalar(0)), camera);
  EXPECT_EQ(result.status, DetectionStatus::kImageTooSmall);
  EXPECT_EQ(result.reason, "image too small: 1x1 is below 16 px");
}

TEST(AprilTagDetector, RejectsNanIntrinsics) {
  AprilTagDetector detector;
  geometry::CameraModel camera = vgaCamera();
  camera.fx = std::numeric_limits<double>::quiet_NaN();
  const DetectionResult result = detector.detect(cv::Mat(480, 640, CV_8UC1, cv::Scalar(128)), camera);
  EXPECT_EQ(result.status, DetectionStatus::kInvalidCamera);
  EXPECT_EQ(result.reason, "invalid camera: intrinsics must be finite with fx, fy and size > 0");
  camera = vgaCamera();
  camera.distortion[1] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(detector.detect(cv::Mat(480, 640, CV_8UC1, cv::Scalar(128)), camera).status,
            DetectionStatus::kInvalidCamera);
}

TEST(AprilTagDetector, RejectsImageOfAnotherSize) {
  AprilTagDetector detector;
  const DetectionResult result = detector.detect(cv::Mat(240, 320, CV_8UC1, cv::Scalar(128)), vgaCamera());
  EXPECT_EQ(result.status, DetectionStatus::kImageSizeMismatch);
  EXPECT_EQ(result.reason, "image size mismatch: image 320x240, camera 640x480");
}

TEST(AprilTagDetector, FindsNothingInUniformOrRandomImages) {
  AprilTagDetector detector;
  cv::Mat noise(480, 640, CV_8UC1);
  cv::randu(noise, 0, 256);
  for (const cv::Mat& image : {cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)), cv::Mat(480, 640, CV_8UC1, cv::Scalar(255)), noise}) {
    const DetectionResult result = detector.detect(image, vgaCamera());
    EXPECT_TRUE(result.ok());
    EXPECT_TRUE(result.detections.empty());
  }
}

/// Few frames, so that the test also runs under the sanitizers; the statistics are in the accuracy test.
class AprilTagDetectorOnRenderedFrames : public ::testing::TestWithParam<AprilTagDetectorParams::Backend> {};

TEST_P(AprilTagDetectorOnRenderedFrames, FindsEveryTagWithItsIdAndCornerOrder) {
  AprilTagDetectorParams params;
  params.backend = GetParam();
  AprilTagDetector detector(params);
  const geometry::CameraModel camera = vgaCamera();
  TargetLayoutParams layout;
  layout.min_side_px = 40;
  RenderOptions options;
  options.intensity_sigma = 3.0;
  DetectionScore score;
  for (const RenderedFrame& frame : renderRandomFrames(camera, layout, options, 6, 11)) {
    const DetectionResult result = detector.detect(frame.image, camera);
    ASSERT_TRUE(result.ok()) << result.reason;
    for (const TargetDetection& d : result.detections) {
      EXPECT_TRUE(d.refined);
      EXPECT_EQ(d.family, TargetFamily::kAprilTag36h11);
      for (int k = 0; k < 4; ++k) {
        EXPECT_TRUE(d.corner_covariances_px2[k].allFinite());
        EXPECT_GT(d.corner_covariances_px2[k].determinant(), 0);
        // No distortion: undistorted equals observed.
        EXPECT_EQ(d.undistorted_corners_px[k], d.corners_px[k]);
      }
    }
    scoreFrame(frame, result, score);
  }
  EXPECT_GE(score.expected, 20);
  EXPECT_EQ(score.matched, score.expected);
  EXPECT_EQ(score.false_detections, 0);
  // A corner in the wrong order is tens of pixels off; refined corners are within a fraction of a pixel.
  EXPECT_LT(score.max_error_px, 0.5);
  EXPECT_LT(score.cornerRmsePx(), 0.15);
}

TEST_P(AprilTagDetectorOnRenderedFrames, AcceptsBgrImages) {
  AprilTagDetectorParams params;
  params.backend = GetParam();
  AprilTagDetector detector(params);
  const geometry::CameraModel camera = vgaCamera();
  RenderOptions options;
  options.format = PixelFormat::kBgr8;
  options.intensity_sigma = 3.0;
  DetectionScore score;
  for (const RenderedFrame& frame : renderRandomFrames(camera, TargetLayoutParams{}, options, 2, 12)) {
    ASSERT_EQ(frame.image.type(), CV_8UC3);
    scoreFrame(frame, detector.detect(frame.image, camera), score);
  }
  EXPECT_GE(score.expected, 6);
  EXPECT_EQ(score.matched, score.expected);
  EXPECT_LT(score.max_error_px, 0.5);
}

INSTANTIATE_TEST_SUITE_P(Backends, AprilTagDetectorOnRenderedFrames,
                         ::testing::Values(AprilTagDetectorParams::Backend::kLibAprilTag,
                                           AprilTagDetectorParams::Backend::kOpenCVAruco),
                         [](const auto& info) {
                           return info.param == AprilTagDetectorParams::Backend::kLibAprilTag ? "LibAprilTag"
                                                                                               : "OpenCVAruco";
                         });

TEST(AprilTagDetector, FindsATagEnteringTheViewInItsFirstFullyVisibleFrame) {
  const geometry::CameraModel camera = vgaCamera();
  scenario::Target target;
  target.id = "entering";
  target.code = 42;
  target.width_m = target.height_m = 0.2;
  target.T_G_T.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  target.T_G_T.translation() = Eigen::Vector3d(0, 0, 2.0);  // about 60 px
  RenderOptions options;
  options.intensity_sigma = 3.0;
  Renderer renderer({target}, options);
  AprilTagDetector detector;  // one detector for the whole sequence, as a service uses it
  int first_visible = -1;
  for (int i = 0; i < 60 && first_visible < 0; ++i) {
    // The camera moves 1 cm (3 px) a frame along +x: the tag enters at the right border.
    geometry::Pose T_G_C = geometry::Pose::Identity();
    T_G_C.translation().x() = -1.2 + 0.01 * i;
    const RenderedFrame frame = renderer.render(camera, T_G_C, static_cast<std::uint64_t>(i));
    const DetectionResult result = detector.detect(frame.image, camera);
    if (frame.targets.empty() || !frame.targets[0].fully_visible) continue;
    first_visible = i;
    ASSERT_EQ(result.detections.size(), 1u) << "frame " << i;
    EXPECT_EQ(result.detections[0].id, 42);
    for (int k = 0; k < 4; ++k)
      EXPECT_LT((result.detections[0].corners_px[k] - frame.targets[0].corners_px[k]).norm(), 0.5);
  }
  EXPECT_GT(first_visible, 0);  // not visible at the start: the tag really entered
}

TEST(AprilTagDetector, WithoutRefinementReportsCoarseCornersAsUnrefined) {
  AprilTagDetectorParams params;
  params.refine = false;
  params.fallback_sigma_px = 1.5;
  AprilTagDetector detector(params);
  const geometry::CameraModel camera = vgaCamera();
  RenderOptions options;
  options.intensity_sigma = 3.0;
  const RenderedFrame frame = renderRandomFrames(camera, TargetLayoutParams{}, options, 1, 13).front();
  const DetectionResult result = detector.detect(frame.image, camera);
  ASSERT_FALSE(result.detections.empty());
  for (const TargetDetection& d : result.detections) {
    EXPECT_FALSE(d.refined);
    EXPECT_DOUBLE_EQ(d.corner_covariances_px2[0](0, 0), 2.25);
  }
}

}  // namespace
}  // namespace daisy::vision
