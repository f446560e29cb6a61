// StreamAprilTagDetector: half size only while every tag of the last frame was large, full size every
// 15th frame and after a frame with no tag or a small one; the tags found are the full search's.
#include "vision/stream_detector.hpp"

#include <gtest/gtest.h>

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

TEST(StreamDetector, SearchesAtHalfSizeOnlyWhileEveryTagIsLarge) {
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

  // Small tags (16-30 px, which the half-size search loses): every frame is searched whole.
  const auto small = frames(16, 30, 20, 12);
  StreamAprilTagDetector small_stream;
  DetectionScore small_score;
  for (const auto& f : small) {
    scoreFrame(f, small_stream.detect(f.image, vga()), small_score);
    EXPECT_TRUE(small_stream.lastWasFullResolution());
  }
  EXPECT_EQ(small_score.matched, small_score.expected);

  // After large tags, a frame with a small one: it may be missed by the reduced search of that frame,
  // then the next frame is searched whole and finds it.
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

}  // namespace
}  // namespace daisy::vision
