#pragma once
/// AprilTag detection for one camera's stream of images. The full-resolution search finds tags down to
/// about 10 px; the half-size search is about 3x faster but loses tags up to 30 px a side (measured on
/// tests/data/real-photos). So, after a frame with tags, the next frame is searched at half size, and at
/// full resolution only in a window around each small tag of the last frame (where it will be unless it
/// moved more than the window's margin). The whole image is searched at full resolution on the first
/// frame, every `full_every`-th frame, and after a frame that found no tag or fewer than the one before
/// (a tag lost, or gone out of view), or when the windows would cover half the image. A small tag that
/// comes into view meanwhile is found within `full_every` frames (0.5 s at 30 Hz with the default).

#include <vector>

#include "vision/apriltag_detector.hpp"

namespace daisy::vision {

struct StreamDetectorParams {
  /// The full-resolution detector's parameters (its decimate is the full search's, normally 1).
  AprilTagDetectorParams detector;
  /// The reduced search's decimation; 1 turns the reduced search off (every frame is searched whole).
  int reduced_decimate = 2;
  /// A tag of the last frame shorter than this a side [px] gets a full-resolution window in the next:
  /// twice the largest side the half-size search lost on the real photographs.
  double large_side_px = 60.0;
  /// A window reaches this far beyond its tag's corners [px], or the tag's longest side if that is more:
  /// how far a tag may move between two frames and still be found there.
  double window_margin_px = 40.0;
  /// At most this many frames in a row are searched reduced before a full one.
  int full_every = 15;
  /// When the windows add up to this fraction of the image or more, the whole image is searched instead.
  double max_window_fraction = 0.5;
};

/// Not thread-safe: one per camera stream.
class StreamAprilTagDetector {
 public:
  explicit StreamAprilTagDetector(StreamDetectorParams params = {});

  /// AprilTagDetector::detect, searching as the stream's last frames call for (see above).
  DetectionResult detect(const cv::Mat& image, const geometry::CameraModel& camera);

  /// Whether the last detect() searched the whole image at full resolution.
  bool lastWasFullResolution() const { return last_full_; }
  /// The full-resolution windows the next detect() searches when it does not search the whole image.
  const std::vector<cv::Rect>& nextWindows() const { return windows_; }
  const StreamDetectorParams& params() const { return params_; }

 private:
  StreamDetectorParams params_;
  AprilTagDetector full_, reduced_;
  std::vector<cv::Rect> windows_;
  size_t last_count_ = 0;
  int reduced_in_a_row_ = 0;
  bool next_may_reduce_ = false;
  bool last_full_ = true;
};

}  // namespace daisy::vision
