#include "libapriltag_reference.hpp"

#include <algorithm>
#include <cctype>

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
}

namespace daisy::vision::testing {

struct LibAprilTagReference::Impl {
  apriltag_family_t* family = tag36h11_create();
  apriltag_detector_t* detector = apriltag_detector_create();
  ~Impl() {
    apriltag_detector_destroy(detector);
    tag36h11_destroy(family);
  }
};

LibAprilTagReference::LibAprilTagReference(float quad_decimate) : impl_(std::make_unique<Impl>()) {
  apriltag_detector_add_family(impl_->detector, impl_->family);
  impl_->detector->quad_decimate = quad_decimate;
  impl_->detector->nthreads = 1;
}

LibAprilTagReference::~LibAprilTagReference() = default;

DetectionResult LibAprilTagReference::detect(const cv::Mat& grey) {
  image_u8_t im{grey.cols, grey.rows, static_cast<int32_t>(grey.step[0]), const_cast<uint8_t*>(grey.data)};
  zarray_t* found = apriltag_detector_detect(impl_->detector, &im);
  DetectionResult result;
  for (int m = 0; m < zarray_size(found); ++m) {
    apriltag_detection_t* det = nullptr;
    zarray_get(found, m, &det);
    TargetDetection d;
    d.id = det->id;
    d.hamming = det->hamming;
    d.quality = det->decision_margin;
    static constexpr int kFromLibAprilTag[4] = {1, 0, 3, 2};
    for (int k = 0; k < 4; ++k) {
      d.corners_px[k] = {det->p[kFromLibAprilTag[k]][0] - 0.5, det->p[kFromLibAprilTag[k]][1] - 0.5};
      d.corner_covariances_px2[k].setIdentity();
    }
    result.detections.push_back(d);
  }
  apriltag_detections_destroy(found);
  return result;
}

bool atImageBorder(const std::array<Eigen::Vector2d, 4>& corners_px, const cv::Mat& image, double margin_px) {
  return std::any_of(corners_px.begin(), corners_px.end(), [&](const Eigen::Vector2d& c) {
    return c.x() < margin_px || c.y() < margin_px || c.x() > image.cols - 1 - margin_px ||
           c.y() > image.rows - 1 - margin_px;
  });
}

std::vector<std::filesystem::path> photographsUnder(const std::string& dir) {
  std::vector<std::filesystem::path> images;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (entry.is_regular_file() && (ext == ".png" || ext == ".jpg" || ext == ".jpeg")) images.push_back(entry.path());
  }
  std::sort(images.begin(), images.end());
  return images;
}

}  // namespace daisy::vision::testing
