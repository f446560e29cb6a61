#pragma once
/// The feature service's pure logic: checks an Image against the camera's CameraInfo, runs the target
/// detector and builds FrameFeatures with undistorted corners (an ideal pinhole camera with the same K)
/// and their covariances. No DDS.

#include <cstdint>
#include <optional>
#include <string>

#include "geometry/camera.hpp"
#include "localization/camera_intake.hpp"
#include "runtime/decision.hpp"
#include "scenario/scenario.hpp"
#include "transport/messages.hpp"
#include "vision/apriltag_detector.hpp"
#include "vision/stream_detector.hpp"
#include "vision/rectangle_detector.hpp"

namespace daisy::feature {

enum class DetectorKind { kAprilTag, kRectangle };

/// "apriltag", "rectangle"; "auto" gives `fallback`. nullopt for anything else.
std::optional<DetectorKind> parseDetector(const std::string& text, DetectorKind fallback);
/// Rectangles when every target of the scenario is a coloured rectangle, else AprilTags (also without
/// a scenario).
DetectorKind defaultDetector(const scenario::Scenario* scenario);

/// Why an input was not turned into FrameFeatures. Each non-ok status has a counter name.
enum class InputStatus {
  kOk,
  kNoCameraInfo,     ///< no usable CameraInfo of this camera yet
  kWrongCamera,      ///< image of another camera (camera_id differs)
  kBadEncoding,      ///< encoding the detector does not take (rectangles need colour)
  kBadStep,          ///< step_bytes smaller than width * bytes per pixel
  kByteCount,        ///< pixels.size() != height * step
  kSizeMismatch,     ///< width x height differ from the CameraInfo's
  kDetectorRejected, ///< the detector refused the image (vision::DetectionStatus)
};
/// Counter suffix of a status: "no_camera_info", "wrong_camera", "bad_encoding", "bad_step",
/// "byte_count", "size_mismatch", "detector_rejected"; "image" for kOk.
const char* toString(InputStatus status);
/// kOk is accepted, every other status a drop ("dropped.<toString>", runtime::counterName).
runtime::Disposition dispositionOf(InputStatus status);

/// Result of one frame.
struct FrameOutcome {
  InputStatus status = InputStatus::kOk;
  std::string detail;              ///< human-readable detail of a failure
  msg::FrameFeatures features;     ///< filled when status is kOk (targets may be empty)
  double detect_us = 0.0;          ///< time spent in the detector
};

/// Detects targets in one camera's images.
class FeatureCore {
 public:
  FeatureCore(std::uint64_t camera_id, DetectorKind kind, vision::AprilTagDetectorParams apriltag = {},
              vision::RectangleDetectorParams rectangle = {});

  /// Offers a camera's calibration (daisy/camera/info or the site): this camera's, when
  /// localization::checkCamera accepts it, replaces the previous one; another camera's is kOtherCamera.
  localization::CameraDecision offerCameraInfo(const localization::CameraCalibration& calibration);
  bool hasCameraInfo() const { return model_.has_value(); }

  /// Checks an image's header against the camera (no detection).
  InputStatus checkImage(const msg::Image& image, std::string* detail = nullptr) const;
  /// Checks, detects and builds the frame's features (same stamp and sequence as the image).
  FrameOutcome process(const msg::Image& image);

  DetectorKind detectorKind() const { return kind_; }

 private:
  std::uint64_t camera_id_;
  DetectorKind kind_;
  std::optional<geometry::CameraModel> model_;
  vision::StreamAprilTagDetector apriltag_;  // one camera's stream: half size while every tag is large
  vision::RectangleDetector rectangle_;
};

}  // namespace daisy::feature
