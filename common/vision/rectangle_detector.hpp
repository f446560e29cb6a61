#pragma once
/// The greenhouse paper's coloured rectangular targets (section 4: 300 mm x 150 mm patches, feature
/// points at the corners; "colored rectangular targets are easy to identify using the traditional image
/// processing algorithms"): colour segmentation in HSV on a half-size copy, outer contours,
/// quadrilateral fit, then sub-pixel corners on the full image (refineQuadCorners on each pixel's
/// colour distance from the rectangle's colour).
///
/// Corner order: DESIGN.md's, with the target's x along its long side (width_to_height >= 1, 2 in the
/// paper): edge 0 -> 1 images a long side, corners clockwise in the image. Which image edges are the
/// long sides is decided by the camera: the assignment whose homography K^-1 H has orthogonal columns
/// of equal length (image lengths alone mislead under strong perspective). A plain rectangle looks the
/// same turned by 180 degrees, so of the two orders left, the one whose edge 0 -> 1 points more to the
/// image's +x (then +y) is reported and `rotation_ambiguous` is set; callers that know the target's
/// orientation (e.g. from the previous pose) resolve it.

#include <array>
#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "geometry/camera.hpp"
#include "vision/corner_refinement.hpp"
#include "vision/detector.hpp"

namespace daisy::vision {

/// One printed colour the detector looks for.
struct RectangleColour {
  int id = 0;                          ///< reported as TargetDetection::id.
  std::array<std::uint8_t, 3> rgb{};  ///< printed colour, 8-bit sRGB.
};

/// The scenario colours (scenario::Colour), each with id = its position in the enum.
std::vector<RectangleColour> defaultRectanglePalette();

/// Parameters of RectangleDetector with their defaults.
struct RectangleDetectorParams {
  std::vector<RectangleColour> palette = defaultRectanglePalette();
  /// Printed width over height of the rectangles (the paper's 300 mm x 150 mm).
  double width_to_height = 2.0;
  /// A pixel belongs to a colour when its hue is within this of the colour's hue [deg].
  double max_hue_difference_deg = 12.0;
  /// Pixels less saturated (HSV S in 0..1) or darker (V in 0..255) are background. The sky texture
  /// reaches S 0.5; the palette's colours are at 0.75 or more even with a raised black level.
  double min_saturation = 0.6;
  double min_value = 30.0;
  /// Smallest blob area in the full image [px^2], and the least fraction of the fitted quadrilateral
  /// the blob must fill.
  double min_area_px2 = 200.0;
  double min_fill = 0.85;
  /// Sub-pixel refinement (the search is not limited by inner structure as for AprilTags).
  bool refine = true;
  CornerRefinementParams refinement = [] {
    CornerRefinementParams p;
    p.search_half_width_px = 3.0;
    p.max_search_fraction = 0.2;
    return p;
  }();
  bool drop_unrefined = false;
  double fallback_sigma_px = 1.0;
};

/// Finds the paper's coloured rectangles in 8-bit BGR images. Not thread-safe: one per thread.
class RectangleDetector {
 public:
  explicit RectangleDetector(RectangleDetectorParams params = {});

  /// Detects rectangles in `image` (CV_8UC3 BGR, camera.width_px x camera.height_px). Returns kOk with
  /// the rectangles found (increasing id; two of one colour are both reported), or a status with a
  /// reason for bad input (checkDetectorInput; a grey image is kWrongImageType: colour is the id).
  DetectionResult detect(const cv::Mat& image, const geometry::CameraModel& camera);

  const RectangleDetectorParams& params() const { return params_; }

 private:
  RectangleDetectorParams params_;
  std::vector<int> hues_;  // OpenCV 8-bit hue (0..179) of each palette colour
  cv::Mat small_, hsv_, mask_, colour_f_, distance_f_, contrast_;
};

}  // namespace daisy::vision
