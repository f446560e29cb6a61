#pragma once
/// What the vision tests and benchmarks compare daisy's detector with: libapriltag 3 itself (one thread,
/// its defaults but for quad_decimate), the photographs of tests/data/real-photos, and the rule for tags
/// at an image's border (they may be cut by it, their corners then wrong: counted neither way).
#include <array>
#include <filesystem>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "vision/detector.hpp"

namespace daisy::vision::testing {

/// libapriltag 3 with quad_decimate (1: full resolution, what finds every tag of the real photographs;
/// 2: its default). Detections carry the id, corners in DESIGN.md's order and OpenCV's pixel convention
/// (libapriltag puts pixel centres at +0.5), identity covariances.
class LibAprilTagReference {
 public:
  explicit LibAprilTagReference(float quad_decimate = 1.0f);
  ~LibAprilTagReference();
  LibAprilTagReference(const LibAprilTagReference&) = delete;
  LibAprilTagReference& operator=(const LibAprilTagReference&) = delete;

  /// The tags in an 8-bit grey image.
  DetectionResult detect(const cv::Mat& grey);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Whether a corner lies within `margin_px` of the image's border.
bool atImageBorder(const std::array<Eigen::Vector2d, 4>& corners_px, const cv::Mat& image, double margin_px = 3.0);

/// The photographs (.png, .jpg, .jpeg, any case) under `dir`, recursively, sorted by path.
std::vector<std::filesystem::path> photographsUnder(const std::string& dir);

}  // namespace daisy::vision::testing
