#include "vision/apriltag_detector.hpp"

#include <algorithm>
#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
}

namespace daisy::vision {

struct AprilTagDetector::Impl {
  AprilTagDetectorParams params;
  apriltag_family_t* family = nullptr;
  apriltag_detector_t* detector = nullptr;
  cv::Ptr<cv::aruco::Dictionary> dictionary;
  cv::Ptr<cv::aruco::DetectorParameters> aruco_params;
  cv::Mat grey;     // conversion buffer for BGR input
  cv::Mat reduced;  // decimated image for libapriltag

  explicit Impl(AprilTagDetectorParams p) : params(std::move(p)) {
    if (params.backend == AprilTagDetectorParams::Backend::kLibAprilTag) {
      family = tag36h11_create();
      detector = apriltag_detector_create();
      apriltag_detector_add_family_bits(detector, family, std::clamp(params.max_hamming, 0, 2));
      detector->quad_decimate = 1.0f;  // decimation is done by area averaging before the call
      detector->quad_sigma = static_cast<float>(params.quad_sigma);
      detector->nthreads = std::max(1, params.threads);
      detector->refine_edges = true;
      detector->qtp.min_white_black_diff = params.min_white_black_diff;
    } else {
      dictionary = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11);
      aruco_params = cv::aruco::DetectorParameters::create();
      aruco_params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_NONE;
    }
  }

  ~Impl() {
    if (detector) apriltag_detector_destroy(detector);
    if (family) tag36h11_destroy(family);
  }

  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  /// Coarse detections of libapriltag on `view` (whole image or a window of it at `origin`, full
  /// resolution pixels): id, corners in DESIGN.md order, hamming, margin. `factor` is the view's reduction.
  void findLibAprilTag(const cv::Mat& view, int factor, cv::Point origin, std::vector<TargetDetection>& out) {
    image_u8_t im{view.cols, view.rows, static_cast<int32_t>(view.step[0]),
                  const_cast<uint8_t*>(view.ptr<uint8_t>())};
    zarray_t* found = apriltag_detector_detect(detector, &im);
    for (int i = 0; i < zarray_size(found); ++i) {
      apriltag_detection_t* det = nullptr;
      zarray_get(found, i, &det);
      if (det->decision_margin < params.min_decision_margin || det->hamming > params.max_hamming) continue;
      TargetDetection d;
      d.family = TargetFamily::kAprilTag36h11;
      d.id = det->id;
      d.hamming = det->hamming;
      d.quality = det->decision_margin;
      // libapriltag's corner order, measured against drawMarker bitmaps: DESIGN.md's corner k is its
      // corner kFromLibAprilTag[k].
      static constexpr int kFromLibAprilTag[4] = {1, 0, 3, 2};
      for (int k = 0; k < 4; ++k) {
        const double* p = det->p[kFromLibAprilTag[k]];
        // libapriltag puts pixel centres at +0.5 (OpenCV at 0), and pixel i of the reduced image covers
        // full pixels factor*i .. factor*i + factor - 1: x = factor * (p - 0.5) + (factor - 1) / 2.
        d.corners_px[k] = {factor * p[0] - 0.5 + origin.x, factor * p[1] - 0.5 + origin.y};
      }
      out.push_back(d);
    }
    apriltag_detections_destroy(found);
  }

  void findLibAprilTag(const cv::Mat& grey_image, std::vector<TargetDetection>& out) {
    const int factor = std::max(1, params.decimate);
    if (factor == 1) return findLibAprilTag(grey_image, 1, {0, 0}, out);
    cv::resize(grey_image, reduced, cv::Size(grey_image.cols / factor, grey_image.rows / factor), 0, 0,
               cv::INTER_AREA);
    findLibAprilTag(reduced, factor, {0, 0}, out);
  }

  /// Full-resolution search of each window (clipped to the image). A detection with a corner within
  /// kWindowEdgePx of a window edge inside the image is left out: its tag may be cut by the window, and
  /// the search of the whole image is the one that judges those. A tag found in two overlapping windows
  /// is reported once.
  void findLibAprilTagInWindows(const cv::Mat& grey_image, const std::vector<cv::Rect>& windows,
                                std::vector<TargetDetection>& out) {
    constexpr double kWindowEdgePx = 2.0;
    const cv::Rect image_rect(0, 0, grey_image.cols, grey_image.rows);
    for (const cv::Rect& requested : windows) {
      const cv::Rect window = requested & image_rect;
      if (window.width < 8 || window.height < 8) continue;
      std::vector<TargetDetection> found;
      findLibAprilTag(grey_image(window), 1, window.tl(), found);
      for (const TargetDetection& d : found) {
        const auto cut = [&](const Eigen::Vector2d& c) {
          return (window.x > 0 && c.x() < window.x + kWindowEdgePx) ||
                 (window.y > 0 && c.y() < window.y + kWindowEdgePx) ||
                 (window.br().x < image_rect.width && c.x() > window.br().x - 1 - kWindowEdgePx) ||
                 (window.br().y < image_rect.height && c.y() > window.br().y - 1 - kWindowEdgePx);
        };
        if (std::any_of(d.corners_px.begin(), d.corners_px.end(), cut)) continue;
        const bool seen = std::any_of(out.begin(), out.end(), [&](const TargetDetection& o) {
          return o.id == d.id && (o.corners_px[0] - d.corners_px[0]).norm() < 1.0;
        });
        if (!seen) out.push_back(d);
      }
    }
  }

  void findAruco(const cv::Mat& grey_image, std::vector<TargetDetection>& out) {
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
    cv::aruco::detectMarkers(grey_image, dictionary, corners, ids, aruco_params);
    for (size_t i = 0; i < ids.size(); ++i) {
      TargetDetection d;
      d.family = TargetFamily::kAprilTag36h11;
      d.id = ids[i];
      for (int k = 0; k < 4; ++k) d.corners_px[k] = {corners[i][k].x, corners[i][k].y};
      out.push_back(d);
    }
  }
};

AprilTagDetector::AprilTagDetector(AprilTagDetectorParams params)
    : impl_(std::make_unique<Impl>(std::move(params))) {}
AprilTagDetector::~AprilTagDetector() = default;
AprilTagDetector::AprilTagDetector(AprilTagDetector&&) noexcept = default;
AprilTagDetector& AprilTagDetector::operator=(AprilTagDetector&&) noexcept = default;

const AprilTagDetectorParams& AprilTagDetector::params() const { return impl_->params; }

DetectionResult AprilTagDetector::detect(const cv::Mat& image, const geometry::CameraModel& camera) {
  return detectIn(image, camera, nullptr);
}

DetectionResult AprilTagDetector::detectInWindows(const cv::Mat& image, const geometry::CameraModel& camera,
                                                  const std::vector<cv::Rect>& windows) {
  return detectIn(image, camera, &windows);
}

DetectionResult AprilTagDetector::detectIn(const cv::Mat& image, const geometry::CameraModel& camera,
                                           const std::vector<cv::Rect>* windows) {
  DetectionResult result = checkDetectorInput(image, camera, {1, 3});
  if (!result.ok()) return result;
  const cv::Mat* grey = &image;
  if (image.channels() == 3) {
    cv::cvtColor(image, impl_->grey, cv::COLOR_BGR2GRAY);
    grey = &impl_->grey;
  }
  const AprilTagDetectorParams& params = impl_->params;
  const bool libapriltag = params.backend == AprilTagDetectorParams::Backend::kLibAprilTag;
  std::vector<TargetDetection> coarse;
  if (libapriltag && windows)
    impl_->findLibAprilTagInWindows(*grey, *windows, coarse);
  else if (libapriltag)
    impl_->findLibAprilTag(*grey, coarse);
  else
    impl_->findAruco(*grey, coarse);

  // Windows are searched at full resolution whatever the decimation.
  const bool full_resolution_backend = libapriltag && (windows || params.decimate <= 1);
  for (TargetDetection& d : coarse) {
    RefinedQuad refined;
    if (params.refine) refined = refineQuadCorners(*grey, camera, d.corners_px, params.refinement);
    const bool small = shortestSidePx(d.corners_px) < params.small_tag_side_px;
    if (params.refine && !refined.ok && !small) continue;  // see drop_unrefined
    if (refined.ok && full_resolution_backend && small) {
      // A small tag: libapriltag's corners, the refinement's uncertainty (see small_tag_side_px).
      d.refined = true;
      for (int k = 0; k < 4; ++k)
        d.corner_covariances_px2[k] = refined.corner_covariances_px2[k] +
                                      params.small_tag_sigma_px * params.small_tag_sigma_px * Eigen::Matrix2d::Identity();
      fillUndistorted(camera, d);
    } else if (!adoptCorners(refined, camera, params.fallback_sigma_px, d) && params.refine && params.drop_unrefined) {
      continue;
    }
    result.detections.push_back(d);
  }
  std::stable_sort(result.detections.begin(), result.detections.end(),
                   [](const TargetDetection& a, const TargetDetection& b) { return a.id < b.id; });
  return result;
}

}  // namespace daisy::vision
