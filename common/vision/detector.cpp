#include "vision/detector.hpp"

#include <algorithm>
#include <opencv2/core.hpp>

namespace daisy::vision {

const char* toString(DetectionStatus status) {
  switch (status) {
    case DetectionStatus::kOk: return "ok";
    case DetectionStatus::kEmptyImage: return "empty image";
    case DetectionStatus::kWrongImageType: return "wrong image type";
    case DetectionStatus::kImageTooSmall: return "image too small";
    case DetectionStatus::kInvalidCamera: return "invalid camera";
    case DetectionStatus::kImageSizeMismatch: return "image size mismatch";
  }
  return "unknown";
}

namespace {
DetectionResult failure(DetectionStatus status, std::string detail) {
  DetectionResult result;
  result.status = status;
  result.reason = std::string(toString(status)) + ": " + detail;
  return result;
}
}  // namespace

DetectionResult checkDetectorInput(const cv::Mat& image, const geometry::CameraModel& camera,
                                   std::initializer_list<int> allowed_channels) {
  if (image.empty()) return failure(DetectionStatus::kEmptyImage, "the image has no pixels");
  const bool channels_ok =
      std::find(allowed_channels.begin(), allowed_channels.end(), image.channels()) != allowed_channels.end();
  if (image.depth() != CV_8U || !channels_ok || image.dims != 2) {
    std::string allowed;
    for (int c : allowed_channels) allowed += (allowed.empty() ? "" : " or ") + std::to_string(c);
    return failure(DetectionStatus::kWrongImageType, "expected 8-bit with " + allowed + " channel(s), got " +
                                                         cv::typeToString(image.type()));
  }
  if (image.cols < kMinImageSidePx || image.rows < kMinImageSidePx)
    return failure(DetectionStatus::kImageTooSmall, std::to_string(image.cols) + "x" +
                                                        std::to_string(image.rows) + " is below " +
                                                        std::to_string(kMinImageSidePx) + " px");
  if (!camera.isValid())
    return failure(DetectionStatus::kInvalidCamera, "intrinsics must be finite with fx, fy and size > 0");
  if (camera.width_px != image.cols || camera.height_px != image.rows)
    return failure(DetectionStatus::kImageSizeMismatch,
                   "image " + std::to_string(image.cols) + "x" + std::to_string(image.rows) + ", camera " +
                       std::to_string(camera.width_px) + "x" + std::to_string(camera.height_px));
  return {};
}

void fillUndistorted(const geometry::CameraModel& camera, TargetDetection& detection) {
  if (!camera.hasDistortion()) {
    detection.undistorted_corners_px = detection.corners_px;
    detection.undistorted_covariances_px2 = detection.corner_covariances_px2;
    return;
  }
  const Eigen::Matrix3d K = camera.K();
  auto undistorted = [&](const Eigen::Vector2d& p) -> Eigen::Vector2d {
    const Eigen::Vector2d n = camera.normalize(p);
    return {K(0, 0) * n.x() + K(0, 2), K(1, 1) * n.y() + K(1, 2)};
  };
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d& p = detection.corners_px[i];
    const Eigen::Vector2d u = undistorted(p);
    // Central differences: the map is smooth and this runs four times per target.
    constexpr double kStep = 0.25;
    Eigen::Matrix2d J;
    for (int axis = 0; axis < 2; ++axis) {
      Eigen::Vector2d delta = Eigen::Vector2d::Zero();
      delta[axis] = kStep;
      J.col(axis) = (undistorted(p + delta) - undistorted(p - delta)) / (2 * kStep);
    }
    detection.undistorted_corners_px[i] = u;
    detection.undistorted_covariances_px2[i] = J * detection.corner_covariances_px2[i] * J.transpose();
  }
}

double shortestSidePx(const std::array<Eigen::Vector2d, 4>& corners_px) {
  double shortest = (corners_px[0] - corners_px[1]).norm();
  for (int k = 1; k < 4; ++k) shortest = std::min(shortest, (corners_px[k] - corners_px[(k + 1) % 4]).norm());
  return shortest;
}

geometry::CameraModel nominalCamera(int width_px, int height_px) {
  geometry::CameraModel camera;
  camera.width_px = width_px;
  camera.height_px = height_px;
  camera.fx = camera.fy = width_px;
  camera.cx = (width_px - 1) / 2.0;
  camera.cy = (height_px - 1) / 2.0;
  return camera;
}

}  // namespace daisy::vision
