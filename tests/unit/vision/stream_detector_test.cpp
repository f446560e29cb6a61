// StreamAprilTagDetector: after a frame with tags, half size plus full-resolution windows around the last
// frame's small tags; the whole image at full size every 15th frame and after a frame that found no tag or
// fewer than the one before. The tags found are the full search's.
#include "vision/stream_detector.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "vision/detector_evaluation.hpp"
#include "vision/renderer.hpp"

namespace daisy::vision {
namespace {

geometry::CameraModel vga() {
  geometry::CameraModel camera;
  camera.width_px = 640;
  camera.height_px = 480;
  camera.fx = camera.fy = 600;
  camera.cx = 319.5;
  camera.cy = 239.5;
  return camera;
}

std::vector<RenderedFrame> frames(double min_side_px, double max_side_px, int count, std::uint64_t seed) {
  TargetLayoutParams layout;
  layout.count = 3;
  layout.min_side_px = min_side_px;
  layout.max_side_px = max_side_px;
  RenderOptions options;
  options.intensity_sigma = 3.0;
  return renderRandomFrames(vga(), layout, options, count, seed);
}

TEST(StreamDetector, SearchesAtHalfSizeAfterAFrameWithTags) {
  const auto large = frames(80, 140, 40, 11);
  StreamAprilTagDetector stream;
  DetectionScore score;
  int full = 0;
  for (size_t i = 0; i < large.size(); ++i) {
    scoreFrame(large[i], stream.detect(large[i].image, vga()), score);
    full += stream.lastWasFullResolution();
    if (i == 0) {
      EXPECT_TRUE(stream.lastWasFullResolution()) << "the first frame is searched whole";
    }
  }
  // Frames 0, 16 and 32 full (15 reduced in a row between them).
  EXPECT_EQ(full, 3);
  EXPECT_EQ(score.matched, score.expected);
  EXPECT_EQ(score.false_detections, 0);

  // After large tags, a frame of small ones: the reduced search of that frame misses some, so the next
  // frame is searched whole and finds them.
  const auto small = frames(16, 20, 2, 12);
  StreamAprilTagDetector mixed;
  mixed.detect(large[0].image, vga());
  mixed.detect(large[1].image, vga());
  EXPECT_FALSE(mixed.lastWasFullResolution());
  mixed.detect(small[0].image, vga());
  DetectionScore after;
  scoreFrame(small[1], mixed.detect(small[1].image, vga()), after);
  EXPECT_TRUE(mixed.lastWasFullResolution());
  EXPECT_EQ(after.matched, after.expected);

  // An empty frame: the next is searched whole.
  StreamAprilTagDetector empty;
  empty.detect(large[0].image, vga());
  empty.detect(cv::Mat(480, 640, CV_8UC1, cv::Scalar(128)), vga());
  empty.detect(large[1].image, vga());
  EXPECT_TRUE(empty.lastWasFullResolution());
}

// A camera swaying in front of small tags (16-40 px, moving up to about 15 px a frame): the windows around
// the last frame's tags find every tag in every frame, and the whole image is searched only every 16th
// frame. The corners are the whole-image search's, but for libapriltag's own corners of tags below 30 px,
// which moved by up to 0.11 px on the layouts tried (its quad fit is not the same to the last bit on
// another image).
TEST(StreamDetector, FindsMovingSmallTagsInWindowsAroundTheLastFrames) {
  std::mt19937_64 rng(21);
  TargetLayoutParams layout;
  layout.count = 4;
  layout.min_side_px = 16;
  layout.max_side_px = 40;
  layout.margin_px = 40;  // room to sway without leaving the image
  RenderOptions options;
  options.intensity_sigma = 3.0;
  Renderer renderer(randomTargetLayout(vga(), layout, rng), options);

  StreamAprilTagDetector stream;
  AprilTagDetector whole;
  DetectionScore score;
  int full = 0, windowed_frames = 0;
  double largest_corner_difference_px = 0;
  constexpr int kFrames = 48;
  for (int i = 0; i < kFrames; ++i) {
    geometry::Pose T_G_C = geometry::Pose::Identity();
    const double phase = 2.0 * M_PI * i / 24.0;
    T_G_C.translation() = Eigen::Vector3d(0.3 * std::sin(phase), 0.15 * std::cos(phase), 0.0);
    T_G_C.rotate(Eigen::AngleAxisd(0.02 * std::sin(1.7 * phase), Eigen::Vector3d::UnitY()));
    const RenderedFrame frame = renderer.render(vga(), T_G_C, 500 + static_cast<std::uint64_t>(i));
    const std::size_t windows = stream.nextWindows().size();
    const DetectionResult found = stream.detect(frame.image, vga());
    ASSERT_TRUE(found.ok());
    scoreFrame(frame, found, score);
    full += stream.lastWasFullResolution();
    windowed_frames += !stream.lastWasFullResolution() && windows > 0;
    const DetectionResult reference = whole.detect(frame.image, vga());
    ASSERT_EQ(found.detections.size(), reference.detections.size()) << "frame " << i;
    for (size_t k = 0; k < found.detections.size(); ++k) {
      ASSERT_EQ(found.detections[k].id, reference.detections[k].id);
      for (int c = 0; c < 4; ++c)
        largest_corner_difference_px =
            std::max(largest_corner_difference_px,
                     (found.detections[k].corners_px[c] - reference.detections[k].corners_px[c]).norm());
    }
  }
  EXPECT_EQ(score.expected, 4 * kFrames) << "every tag stays in view";
  EXPECT_EQ(score.matched, score.expected);
  EXPECT_EQ(score.false_detections, 0);
  EXPECT_EQ(full, 3) << "frames 0, 16 and 32";
  EXPECT_EQ(windowed_frames, kFrames - 3);
  EXPECT_LT(largest_corner_difference_px, 0.15);
  std::printf("moving small tags: %d of %d frames searched whole, corners within %.4f px of the whole search\n",
              full, kFrames, largest_corner_difference_px);
}

// A tag that moves beyond its window is lost for that frame only: the next frame is searched whole.
TEST(StreamDetector, SearchesWholeAfterATagIsLost) {
  std::mt19937_64 rng(22);
  TargetLayoutParams layout;
  layout.count = 2;
  layout.min_side_px = 16;
  layout.max_side_px = 20;  // too small for the half-size search
  layout.margin_px = 60;
  Renderer renderer(randomTargetLayout(vga(), layout, rng), {});
  StreamAprilTagDetector stream;
  geometry::Pose T_G_C = geometry::Pose::Identity();
  const RenderedFrame first = renderer.render(vga(), T_G_C);
  ASSERT_EQ(first.targets.size(), 2u);
  EXPECT_EQ(stream.detect(first.image, vga()).detections.size(), 2u);
  // The tags are 6-7.5 m away: a step of 0.9 m moves them 70-90 px, beyond their windows.
  T_G_C.translation().x() = 0.9;
  const RenderedFrame moved = renderer.render(vga(), T_G_C);
  DetectionScore jumped, after;
  scoreFrame(moved, stream.detect(moved.image, vga()), jumped);
  EXPECT_FALSE(stream.lastWasFullResolution());
  ASSERT_GE(jumped.expected, 1);
  EXPECT_EQ(jumped.matched, 0);
  scoreFrame(moved, stream.detect(moved.image, vga()), after);
  EXPECT_TRUE(stream.lastWasFullResolution());
  EXPECT_EQ(after.matched, after.expected);
}

// Many small tags: their windows would cover more than half the image, so it is searched whole.
TEST(StreamDetector, SearchesWholeWhenTheWindowsWouldCoverHalfTheImage) {
  std::mt19937_64 rng(23);
  TargetLayoutParams layout;
  layout.count = 10;
  layout.min_side_px = 40;
  layout.max_side_px = 55;
  layout.margin_px = 4;
  Renderer renderer(randomTargetLayout(vga(), layout, rng), {});
  const RenderedFrame frame = renderer.render(vga(), geometry::Pose::Identity());
  ASSERT_GE(frame.targets.size(), 8u);
  StreamAprilTagDetector stream;
  stream.detect(frame.image, vga());
  double area = 0;
  for (const cv::Rect& w : stream.nextWindows()) area += (w & cv::Rect(0, 0, 640, 480)).area();
  ASSERT_GE(area, 0.5 * 640 * 480);
  EXPECT_EQ(stream.detect(frame.image, vga()).detections.size(), frame.targets.size());
  EXPECT_TRUE(stream.lastWasFullResolution());

  StreamDetectorParams always_windows;
  always_windows.max_window_fraction = 100;
  StreamAprilTagDetector windowed(always_windows);
  windowed.detect(frame.image, vga());
  EXPECT_EQ(windowed.detect(frame.image, vga()).detections.size(), frame.targets.size());
  EXPECT_FALSE(windowed.lastWasFullResolution());
}

}  // namespace
}  // namespace daisy::vision
