#pragma once
/// What every target detector in common/vision returns: per target its id, four corners in the target
/// frame's corner order (DESIGN.md: corner 0 at (-s/2, s/2, 0), then clockwise seen from the front),
/// a 2x2 covariance per corner, and the undistorted corners. Pixels follow OpenCV's convention (the
/// centre of the top-left pixel is (0, 0)).

#include <Eigen/Core>
#include <array>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "geometry/camera.hpp"
#include "scenario/scenario.hpp"

namespace daisy::vision {

/// Kinds of planar target daisy detects: the scenario's (AprilTag 36h11, id the tag code; the greenhouse
/// paper's coloured rectangles, id from the colour).
using TargetFamily = scenario::TargetFamily;

/// Why a detector call produced no detections (kOk when it ran; an image without targets is kOk).
enum class DetectionStatus {
  kOk,
  kEmptyImage,          ///< image has no pixels.
  kWrongImageType,      ///< depth or channel count the detector does not take.
  kImageTooSmall,       ///< smaller than kMinImageSidePx in width or height.
  kInvalidCamera,       ///< non-finite or non-positive intrinsics (CameraModel::isValid() false).
  kImageSizeMismatch,   ///< image size differs from the camera's.
};

/// Human-readable name of a status, e.g. "empty image".
const char* toString(DetectionStatus status);

/// Smallest image side a detector accepts.
inline constexpr int kMinImageSidePx = 16;

/// One target found in one image.
struct TargetDetection {
  TargetFamily family = TargetFamily::kAprilTag36h11;
  int id = -1;
  /// Corners as observed (distortion included), in the target frame's corner order [px].
  std::array<Eigen::Vector2d, 4> corners_px{};
  /// Covariance of each corner in corners_px [px^2], from the edge fits' residuals (image noise) and
  /// the edges' length and direction (local gradient structure).
  std::array<Eigen::Matrix2d, 4> corner_covariances_px2{};
  /// The corners as an ideal pinhole camera with the same K sees them: K * normalize(corners_px) [px].
  /// Equal to corners_px when the camera has no distortion.
  std::array<Eigen::Vector2d, 4> undistorted_corners_px{};
  /// Covariance of undistorted_corners_px [px^2].
  std::array<Eigen::Matrix2d, 4> undistorted_covariances_px2{};
  /// True when sub-pixel edge refinement succeeded; false: coarse corners with a conservative covariance.
  bool refined = false;
  /// AprilTag: bits corrected when decoding. Rectangles: 0.
  int hamming = 0;
  /// AprilTag (libapriltag backend): decision margin. Rectangles: mean colour distance inside vs outside.
  double quality = 0;
  /// True for rectangles: a plain rectangle looks the same turned by 180 degrees, so corner 0 is the one
  /// chosen by RectangleDetector's rule (see rectangle_detector.hpp), not a printed feature.
  bool rotation_ambiguous = false;
};

/// Result of one detector call: a status with a reason, and the detections (empty unless kOk).
struct DetectionResult {
  DetectionStatus status = DetectionStatus::kOk;
  std::string reason;  ///< empty when status is kOk.
  std::vector<TargetDetection> detections;
  bool ok() const { return status == DetectionStatus::kOk; }
};

/// Checks an image and its camera before detection. `allowed_channels` lists the channel counts the
/// caller takes (8-bit only). Returns kOk with an empty reason, or the first problem found.
DetectionResult checkDetectorInput(const cv::Mat& image, const geometry::CameraModel& camera,
                                   std::initializer_list<int> allowed_channels);

/// The shortest side of a quadrilateral given by its corners in order [px].
double shortestSidePx(const std::array<Eigen::Vector2d, 4>& corners_px);

/// A pinhole camera of an image's size, without distortion (focal length the width, principal point the
/// centre): what a detector needs when the intrinsics are unknown. Corners do not depend on it.
geometry::CameraModel nominalCamera(int width_px, int height_px);

/// Fills undistorted_corners_px and undistorted_covariances_px2 of `detection` from corners_px and
/// corner_covariances_px2 through `camera` (first-order propagation of the covariance).
void fillUndistorted(const geometry::CameraModel& camera, TargetDetection& detection);

}  // namespace daisy::vision
