#include "vision/stream_detector.hpp"

#include <algorithm>

namespace daisy::vision {
namespace {

AprilTagDetectorParams reducedOf(AprilTagDetectorParams params, int decimate) {
  params.decimate = std::max(1, decimate);
  return params;
}

}  // namespace

StreamAprilTagDetector::StreamAprilTagDetector(StreamDetectorParams params)
    : params_(std::move(params)), full_(params_.detector), reduced_(reducedOf(params_.detector, params_.reduced_decimate)) {}

DetectionResult StreamAprilTagDetector::detect(const cv::Mat& image, const geometry::CameraModel& camera) {
  const bool reduce = next_may_reduce_ && params_.reduced_decimate > params_.detector.decimate &&
                      reduced_in_a_row_ < params_.full_every;
  DetectionResult result = reduce ? reduced_.detect(image, camera) : full_.detect(image, camera);
  last_full_ = !reduce;
  reduced_in_a_row_ = reduce ? reduced_in_a_row_ + 1 : 0;
  next_may_reduce_ = result.ok() && !result.detections.empty() &&
                     std::all_of(result.detections.begin(), result.detections.end(), [&](const TargetDetection& d) {
                       return shortestSidePx(d.corners_px) >= params_.large_side_px;
                     });
  return result;
}

}  // namespace daisy::vision
