#pragma once
/// AprilTag 36h11 detection with sub-pixel corners and per-corner covariances.
///
/// Two backends find and decode the tags; corners are then refined on the full-resolution image by
/// refineQuadCorners (corner_refinement.hpp), except on tags too small for it (small_tag_side_px):
/// - kLibAprilTag (default): libapriltag 3, one thread, on the full-resolution image (decimate = 1) or
///   on a copy reduced by area averaging. On the real photographs of tests/data/real-photos it finds
///   every tag libapriltag finds, about twice as fast (tests/bench/vision).
/// - kOpenCVAruco: cv::aruco::detectMarkers with DICT_APRILTAG_36h11 and no corner refinement of
///   its own.
/// Corners come out in DESIGN.md's order (OpenCV's marker convention).

#include <memory>
#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>
#include <vector>

#include "geometry/camera.hpp"
#include "vision/corner_refinement.hpp"
#include "vision/detector.hpp"

namespace daisy::vision {

/// Parameters of AprilTagDetector with their defaults.
struct AprilTagDetectorParams {
  enum class Backend { kLibAprilTag, kOpenCVAruco };
  Backend backend = Backend::kLibAprilTag;

  // libapriltag backend.
  /// Reduction of the image before the quad search: 1 full size; 2 halves each side by area averaging
  /// (cv::resize INTER_AREA) and decodes on the reduced image. Full size by default: on the real
  /// photographs of tests/data/real-photos/dt-apriltags, 2 loses 27 of their 71 tags, and over all the
  /// photographs there it loses tags up to 30 px a side; 1 finds them all. 2 is about 3x faster and
  /// fits only where every tag is larger.
  int decimate = 1;
  /// libapriltag's Gaussian blur of the (reduced) image before thresholding [px]; 0 for none.
  double quad_sigma = 0.0;
  /// libapriltag's min_white_black_diff: tiles with less local contrast are not thresholded
  /// [grey levels]. Raising it from libapriltag's 5 removes noise-only tiles, the main cost on noisy
  /// images (measured on rendered VGA frames: 5.8 ms at 5, 1.9 at 20, 1.3 at 30 for sigma = 3); tags
  /// need a printed contrast above it after exposure.
  int min_white_black_diff = 30;
  /// Most bits corrected when decoding (libapriltag accepts at most 2, its default). 2: a tag of the
  /// real photographs decodes only so; 36h11's codes are 11 bits apart, and the decision margin still
  /// gates what is decoded.
  int max_hamming = 2;
  /// Detections with a lower libapriltag decision margin are dropped.
  double min_decision_margin = 20.0;
  int threads = 1;

  /// Sub-pixel edge refinement on the full image; when off or when it fails, the backend's corners are
  /// reported with covariance fallback_sigma_px^2 * I and refined = false.
  bool refine = true;
  CornerRefinementParams refinement;
  /// Below this shortest side [px], at full resolution (decimate = 1), the corners are libapriltag's own
  /// edge fit, not refineQuadCorners' (which needs room across each edge: on rendered tags of 16-30 px at
  /// noise sigma 3 its corners were 0.23 px RMS, libapriltag's 0.11 px; from 30 px up 0.03 px against
  /// 0.09 px). Their covariance is the refinement's plus small_tag_sigma_px^2 * I (mean squared
  /// Mahalanobis distance per corner 0.5-1.1 of its expectation on 14-30 px tags at sigma 1-6, blur 0-1).
  double small_tag_side_px = 30.0;
  double small_tag_sigma_px = 0.06;
  /// Drop a detection whose refinement failed (true) or report it unrefined (false). A tag of
  /// small_tag_side_px or more whose refinement fails is dropped either way: its edges are not straight
  /// steps along their length. On rendered aisles those were tags cut by the image border or an
  /// occluder, libapriltag's corners 7-9 px off; on the real photographs no tag of 30 px or more failed.
  bool drop_unrefined = false;
  double fallback_sigma_px = 1.0;
};

/// Finds AprilTag 36h11 tags in 8-bit grey (or BGR, converted) images. Not thread-safe: one detector
/// per thread. Never throws on bad input; see detect().
class AprilTagDetector {
 public:
  explicit AprilTagDetector(AprilTagDetectorParams params = {});
  ~AprilTagDetector();
  AprilTagDetector(AprilTagDetector&&) noexcept;
  AprilTagDetector& operator=(AprilTagDetector&&) noexcept;
  AprilTagDetector(const AprilTagDetector&) = delete;
  AprilTagDetector& operator=(const AprilTagDetector&) = delete;

  /// Detects the tags in `image` (CV_8UC1 or CV_8UC3, camera.width_px x camera.height_px) taken by
  /// `camera`. Returns kOk with the tags found (in increasing id order; a code seen twice is reported
  /// twice), or a status with a reason for bad input (checkDetectorInput).
  DetectionResult detect(const cv::Mat& image, const geometry::CameraModel& camera);

  /// detect() on the given windows of the image only (full resolution, whatever `decimate`; the
  /// libapriltag backend only, the ArUco one searches the whole image). A tag is found when it lies
  /// wholly inside a window, at least 2 px from its edges where they are inside the image; a tag inside
  /// two windows is reported once. Corners are refined on the whole image as in detect().
  DetectionResult detectInWindows(const cv::Mat& image, const geometry::CameraModel& camera,
                                  const std::vector<cv::Rect>& windows);

  const AprilTagDetectorParams& params() const;

 private:
  DetectionResult detectIn(const cv::Mat& image, const geometry::CameraModel& camera,
                           const std::vector<cv::Rect>* windows);

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace daisy::vision
