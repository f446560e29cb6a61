#pragma once
/// AprilTag detection for one camera's stream of images: the full-resolution search finds tags down to
/// about 10 px, the half-size search is about 3x faster but loses tags up to 30 px a side (measured on
/// tests/data/real-photos). While every tag of the last frame was large, the next frame is searched at
/// half size; every `full_every`-th frame, and after any frame with no tag or a small one, at full size.
/// A small tag that comes into view while the stream is searched at half size is found within
/// `full_every` frames (0.5 s at 30 Hz with the default).

#include "vision/apriltag_detector.hpp"

namespace daisy::vision {

struct StreamDetectorParams {
  /// The full-resolution detector's parameters (its decimate is the full search's, normally 1).
  AprilTagDetectorParams detector;
  /// The reduced search's decimation; 1 turns the reduced search off.
  int reduced_decimate = 2;
  /// Every tag of the last frame at least this long a side [px] lets the next frame be searched reduced:
  /// twice the largest side the half-size search lost on the real photographs.
  double large_side_px = 60.0;
  /// At most this many frames in a row are searched reduced before a full one.
  int full_every = 15;
};

/// Not thread-safe: one per camera stream.
class StreamAprilTagDetector {
 public:
  explicit StreamAprilTagDetector(StreamDetectorParams params = {});

  /// AprilTagDetector::detect, at the resolution the stream's last frames call for.
  DetectionResult detect(const cv::Mat& image, const geometry::CameraModel& camera);

  /// Whether the last detect() searched the full image.
  bool lastWasFullResolution() const { return last_full_; }
  const StreamDetectorParams& params() const { return params_; }

 private:
  StreamDetectorParams params_;
  AprilTagDetector full_, reduced_;
  int reduced_in_a_row_ = 0;
  bool next_may_reduce_ = false;
  bool last_full_ = true;
};

}  // namespace daisy::vision
