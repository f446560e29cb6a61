// AprilTag detector accuracy and robustness on long rendered sequences (label `accuracy`: normal build
// only). Each test prints what it measured; the bounds are the goals or, for the robustness cases,
// the measured value with a margin (noted at each bound).
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>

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

void print(const char* name, const DetectionScore& s) {
  std::printf("[measured] %-34s frames %d expected %d matched %d rate %.4f false %d rmse %.4f px max %.3f px "
              "covariance consistency %.2f\n",
              name, s.frames, s.expected, s.matched, s.detectionRate(), s.false_detections, s.cornerRmsePx(),
              s.max_error_px, s.covarianceConsistency());
}

/// Scores `detector` on `frames` random frames; targets with side >= min_side_px are expected.
DetectionScore run(AprilTagDetector& detector, const geometry::CameraModel& camera, const TargetLayoutParams& layout,
                   const RenderOptions& options, int frames, std::uint64_t seed, double min_side_px) {
  DetectionScore score;
  for (const RenderedFrame& frame : renderRandomFrames(camera, layout, options, frames, seed))
    scoreFrame(frame, detector.detect(frame.image, camera), score, min_side_px);
  return score;
}

class AprilTagAccuracy : public ::testing::TestWithParam<AprilTagDetectorParams::Backend> {
 protected:
  AprilTagDetector detector_{[] {
    AprilTagDetectorParams p;
    p.backend = GetParam();
    return p;
  }()};
};

TEST_P(AprilTagAccuracy, DetectsTagsOf30PxAndMoreAtSigma3) {
  TargetLayoutParams layout;
  layout.min_side_px = 30;
  layout.max_side_px = 120;
  RenderOptions options;
  options.intensity_sigma = 3.0;
  const DetectionScore score = run(detector_, vgaCamera(), layout, options, 250, 101, 30);
  print("sigma 3, side 30..120", score);
  EXPECT_GE(score.expected, 900);
  EXPECT_GE(score.detectionRate(), 0.99);
  EXPECT_EQ(score.false_detections, 0);
}

TEST_P(AprilTagAccuracy, CornerRmseOfTagsOf40PxAndMoreAtSigma3) {
  TargetLayoutParams layout;
  layout.min_side_px = 40;
  layout.max_side_px = 160;
  RenderOptions options;
  options.intensity_sigma = 3.0;
  const DetectionScore score = run(detector_, vgaCamera(), layout, options, 250, 102, 40);
  print("sigma 3, side 40..160", score);
  EXPECT_GE(score.expected, 900);
  EXPECT_LE(score.cornerRmsePx(), 0.25);
  EXPECT_GE(score.detectionRate(), 0.99);
  // The reported covariances match the measured errors: mean squared Mahalanobis distance per corner
  // within a factor of 2 of its expectation.
  EXPECT_GT(score.covarianceConsistency(), 0.5);
  EXPECT_LT(score.covarianceConsistency(), 2.0);
}

TEST_P(AprilTagAccuracy, NoFalseDetectionsOnBackgroundOnlyAtSigma8) {
  const geometry::CameraModel camera = vgaCamera();
  std::mt19937_64 rng(103);
  std::uniform_real_distribution<double> offset(-20.0, 20.0);
  // The OpenCV backend takes about 70 ms a frame on these images: 200 frames for it, 1000 for the default.
  const int frames_per_background = GetParam() == AprilTagDetectorParams::Backend::kLibAprilTag ? 500 : 100;
  int detections = 0;
  for (BackgroundKind background : {BackgroundKind::kCeiling, BackgroundKind::kSky}) {
    RenderOptions options;
    options.background = background;
    options.intensity_sigma = 8.0;
    options.seed = 103;
    Renderer renderer({}, options);
    for (int i = 0; i < frames_per_background; ++i) {
      // The camera moves so every frame shows another part of the texture.
      geometry::Pose T_G_C = geometry::Pose::Identity();
      T_G_C.translation() = Eigen::Vector3d(offset(rng), offset(rng), 0);
      const RenderedFrame frame = renderer.render(camera, T_G_C, static_cast<std::uint64_t>(i));
      detections += static_cast<int>(detector_.detect(frame.image, camera).detections.size());
    }
  }
  std::printf("[measured] background only, sigma 8, %d frames: %d detections\n", 2 * frames_per_background,
              detections);
  EXPECT_EQ(detections, 0);
}

INSTANTIATE_TEST_SUITE_P(Backends, AprilTagAccuracy,
                         ::testing::Values(AprilTagDetectorParams::Backend::kLibAprilTag,
                                           AprilTagDetectorParams::Backend::kOpenCVAruco),
                         [](const auto& info) {
                           return info.param == AprilTagDetectorParams::Backend::kLibAprilTag ? "LibAprilTag"
                                                                                               : "OpenCVAruco";
                         });

TEST(AprilTagRobustness, Blur) {
  AprilTagDetector detector;
  TargetLayoutParams layout;
  layout.min_side_px = 40;
  for (double blur : {1.0, 2.0}) {
    RenderOptions options;
    options.intensity_sigma = 3.0;
    options.blur_sigma_px = blur;
    const DetectionScore score = run(detector, vgaCamera(), layout, options, 100, 104, 40);
    print(("blur sigma " + std::to_string(blur) + " px").c_str(), score);
    EXPECT_GE(score.detectionRate(), 0.99) << blur;
    EXPECT_EQ(score.false_detections, 0);
    // Measured 0.034 px (blur 1 px) and 0.17 px (blur 2 px: the blurred data bits and corners bias
    // the edge points; the covariance then underestimates the error by a factor of about 2.6).
    EXPECT_LE(score.cornerRmsePx(), blur < 1.5 ? 0.1 : 0.3) << blur;
  }
}

TEST(AprilTagRobustness, ExposureChange) {
  AprilTagDetector detector;
  TargetLayoutParams layout;
  layout.min_side_px = 40;
  struct Exposure {
    double gain, offset, max_rmse_px;
  };
  // Dark (tag contrast 205 -> 62 grey levels; measured rmse 0.047 px), and bright with the white
  // clipped at 255 (measured 0.18 px: clipping makes the edge profile asymmetric, a bias the
  // covariance does not see).
  for (Exposure e : {Exposure{0.3, 0.0, 0.1}, Exposure{1.3, 20.0, 0.25}}) {
    RenderOptions options;
    options.intensity_sigma = 3.0;
    options.exposure_gain = e.gain;
    options.exposure_offset = e.offset;
    const DetectionScore score = run(detector, vgaCamera(), layout, options, 100, 105, 40);
    print(("exposure gain " + std::to_string(e.gain) + " offset " + std::to_string(e.offset)).c_str(), score);
    EXPECT_GE(score.detectionRate(), 0.99);
    EXPECT_EQ(score.false_detections, 0);
    EXPECT_LE(score.cornerRmsePx(), e.max_rmse_px);
  }
}

TEST(AprilTagRobustness, LensDistortion) {
  AprilTagDetector detector;
  geometry::CameraModel camera = vgaCamera();
  camera.distortion = {-0.28, 0.09, 0.001, -0.0005, 0.0};
  TargetLayoutParams layout;
  layout.min_side_px = 40;
  RenderOptions options;
  options.intensity_sigma = 3.0;
  DetectionScore score;
  double sum_squared_undistorted = 0;
  int corners = 0;
  for (const RenderedFrame& frame : renderRandomFrames(camera, layout, options, 100, 106)) {
    const DetectionResult result = detector.detect(frame.image, camera);
    scoreFrame(frame, result, score, 40);
    for (const TargetDetection& d : result.detections)
      for (const RenderedTarget& t : frame.targets) {
        if (t.code != d.id || !t.fully_visible) continue;
        for (int k = 0; k < 4; ++k) {
          const Eigen::Vector2d n = camera.normalize(t.corners_px[k]);
          const Eigen::Vector2d truth(camera.fx * n.x() + camera.cx, camera.fy * n.y() + camera.cy);
          sum_squared_undistorted += (d.undistorted_corners_px[k] - truth).squaredNorm();
          ++corners;
        }
      }
  }
  const double undistorted_rmse = std::sqrt(sum_squared_undistorted / std::max(corners, 1));
  print("distortion k1 -0.28 k2 0.09", score);
  std::printf("[measured] distortion: undistorted corner rmse %.4f px over %d corners\n", undistorted_rmse, corners);
  EXPECT_GE(score.detectionRate(), 0.99);
  EXPECT_EQ(score.false_detections, 0);
  // Measured 0.025 px and 0.026 px.
  EXPECT_LE(score.cornerRmsePx(), 0.06);
  EXPECT_LE(undistorted_rmse, 0.06);
  EXPECT_GT(score.covarianceConsistency(), 0.5);
  EXPECT_LT(score.covarianceConsistency(), 2.0);
}

TEST(AprilTagRobustness, BorderOcclusion) {
  AprilTagDetector detector;
  const geometry::CameraModel camera = vgaCamera();
  TargetLayoutParams layout;
  layout.min_side_px = 40;
  layout.count = 6;
  RenderOptions options;
  options.intensity_sigma = 3.0;
  options.occlusion = {70, 50, 70, 50, 40.0};
  DetectionScore score;
  int partial = 0, partial_detected = 0;
  double partial_max_error = 0;
  for (const RenderedFrame& frame : renderRandomFrames(camera, layout, options, 150, 107)) {
    const DetectionResult result = detector.detect(frame.image, camera);
    scoreFrame(frame, result, score, 40);
    for (const RenderedTarget& t : frame.targets) {
      if (t.fully_visible) continue;
      ++partial;
      for (const TargetDetection& d : result.detections) {
        if (d.id != t.code) continue;
        ++partial_detected;
        for (int k = 0; k < 4; ++k) partial_max_error = std::max(partial_max_error, (d.corners_px[k] - t.corners_px[k]).norm());
      }
    }
  }
  print("occluder bands 70/50 px", score);
  std::printf("[measured] occlusion: %d partly covered tags, %d detected, their largest corner error %.3f px\n",
              partial, partial_detected, partial_max_error);
  EXPECT_GE(partial, 100);
  EXPECT_GE(score.detectionRate(), 0.99);
  EXPECT_EQ(score.false_detections, 0);
  // A partly covered tag is either missed or found with its corners in place.
  EXPECT_LE(partial_max_error, 1.0);
}

}  // namespace
}  // namespace daisy::vision
