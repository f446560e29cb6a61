#include "vision/stream_detector.hpp"

#include <algorithm>
#include <cmath>

namespace daisy::vision {
namespace {

AprilTagDetectorParams reducedOf(AprilTagDetectorParams params, int decimate) {
  params.decimate = std::max(1, decimate);
  return params;
}

double longestSidePx(const std::array<Eigen::Vector2d, 4>& corners_px) {
  double longest = 0;
  for (int k = 0; k < 4; ++k) longest = std::max(longest, (corners_px[k] - corners_px[(k + 1) % 4]).norm());
  return longest;
}

Eigen::Vector2d centreOf(const TargetDetection& d) {
  return (d.corners_px[0] + d.corners_px[1] + d.corners_px[2] + d.corners_px[3]) / 4.0;
}

/// The corners' bounding box grown by the margin, on libapriltag's 4 px tile grid so that a window is
/// thresholded as the whole image is.
cv::Rect windowAround(const TargetDetection& d, double margin_px) {
  constexpr int kTile = 4;
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const Eigen::Vector2d& c : d.corners_px) {
    x0 = std::min(x0, c.x());
    y0 = std::min(y0, c.y());
    x1 = std::max(x1, c.x());
    y1 = std::max(y1, c.y());
  }
  const double margin = std::max(margin_px, longestSidePx(d.corners_px));
  const int left = static_cast<int>(std::floor((x0 - margin) / kTile)) * kTile;
  const int top = static_cast<int>(std::floor((y0 - margin) / kTile)) * kTile;
  const int right = static_cast<int>(std::ceil((x1 + margin) / kTile)) * kTile;
  const int bottom = static_cast<int>(std::ceil((y1 + margin) / kTile)) * kTile;
  return {std::max(0, left), std::max(0, top), right - std::max(0, left), bottom - std::max(0, top)};
}

/// The reduced search's result with each tag the windows found put in place of its reduced detection.
void mergeWindowed(DetectionResult& reduced, DetectionResult&& windowed) {
  for (TargetDetection& d : windowed.detections) {
    const double side = shortestSidePx(d.corners_px);
    auto& kept = reduced.detections;
    kept.erase(std::remove_if(kept.begin(), kept.end(),
                              [&](const TargetDetection& r) {
                                return r.id == d.id && (centreOf(r) - centreOf(d)).norm() < side;
                              }),
               kept.end());
    reduced.detections.push_back(std::move(d));
  }
  std::stable_sort(reduced.detections.begin(), reduced.detections.end(),
                   [](const TargetDetection& a, const TargetDetection& b) { return a.id < b.id; });
}

}  // namespace

StreamAprilTagDetector::StreamAprilTagDetector(StreamDetectorParams params)
    : params_(std::move(params)), full_(params_.detector), reduced_(reducedOf(params_.detector, params_.reduced_decimate)) {}

DetectionResult StreamAprilTagDetector::detect(const cv::Mat& image, const geometry::CameraModel& camera) {
  // Windows that cover much of the image cost more than one search of all of it.
  double window_area = 0;
  for (const cv::Rect& w : windows_) window_area += (w & cv::Rect(0, 0, image.cols, image.rows)).area();
  const bool reduce = next_may_reduce_ && params_.reduced_decimate > params_.detector.decimate &&
                      reduced_in_a_row_ < params_.full_every &&
                      window_area < params_.max_window_fraction * image.cols * image.rows;
  DetectionResult result;
  if (!reduce) {
    result = full_.detect(image, camera);
  } else {
    result = reduced_.detect(image, camera);
    if (result.ok() && !windows_.empty()) mergeWindowed(result, full_.detectInWindows(image, camera, windows_));
  }
  last_full_ = !reduce;
  reduced_in_a_row_ = reduce ? reduced_in_a_row_ + 1 : 0;
  const size_t count = result.ok() ? result.detections.size() : 0;
  next_may_reduce_ = count > 0 && (!reduce || count >= last_count_);
  last_count_ = count;
  windows_.clear();
  for (const TargetDetection& d : result.detections)
    if (shortestSidePx(d.corners_px) < params_.large_side_px) windows_.push_back(windowAround(d, params_.window_margin_px));
  return result;
}

}  // namespace daisy::vision
