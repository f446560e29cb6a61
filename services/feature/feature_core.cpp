#include "feature/feature_core.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "runtime/detection_message.hpp"
#include "runtime/ids.hpp"

namespace daisy::feature {

std::optional<DetectorKind> parseDetector(const std::string& text, DetectorKind fallback) {
  if (text == "apriltag") return DetectorKind::kAprilTag;
  if (text == "rectangle") return DetectorKind::kRectangle;
  if (text == "auto") return fallback;
  return std::nullopt;
}

DetectorKind defaultDetector(const scenario::Scenario* scenario) {
  if (scenario == nullptr || scenario->targets.empty()) return DetectorKind::kAprilTag;
  const bool all_rectangles = std::all_of(scenario->targets.begin(), scenario->targets.end(), [](const auto& t) {
    return t.family == scenario::TargetFamily::kRectangle;
  });
  return all_rectangles ? DetectorKind::kRectangle : DetectorKind::kAprilTag;
}

runtime::Disposition dispositionOf(InputStatus status) {
  return status == InputStatus::kOk ? runtime::Disposition::kAccepted : runtime::Disposition::kDropped;
}

const char* toString(InputStatus status) {
  switch (status) {
    case InputStatus::kOk: return "image";
    case InputStatus::kNoCameraInfo: return "no_camera_info";
    case InputStatus::kWrongCamera: return "wrong_camera";
    case InputStatus::kBadEncoding: return "bad_encoding";
    case InputStatus::kBadStep: return "bad_step";
    case InputStatus::kByteCount: return "byte_count";
    case InputStatus::kSizeMismatch: return "size_mismatch";
    case InputStatus::kDetectorRejected: return "detector_rejected";
  }
  return "unknown";
}

FeatureCore::FeatureCore(std::uint64_t camera_id, DetectorKind kind, vision::AprilTagDetectorParams apriltag,
                         vision::RectangleDetectorParams rectangle)
    : camera_id_(camera_id), kind_(kind), apriltag_(vision::StreamDetectorParams{std::move(apriltag)}), rectangle_(std::move(rectangle)) {}

localization::CameraDecision FeatureCore::offerCameraInfo(const localization::CameraCalibration& calibration) {
  if (calibration.camera_id != camera_id_) return localization::CameraDecision::kOtherCamera;
  const localization::CameraIntake intake = localization::checkCamera(calibration);
  if (intake.camera) model_ = intake.camera->model;
  return intake.decision;
}

InputStatus FeatureCore::checkImage(const msg::Image& image, std::string* detail) const {
  auto fail = [&](InputStatus status, std::string text) {
    if (detail) *detail = std::move(text);
    return status;
  };
  if (image.camera_id != camera_id_) return fail(InputStatus::kWrongCamera, "image of camera id " + std::to_string(image.camera_id));
  if (!model_) return fail(InputStatus::kNoCameraInfo, "no CameraInfo of this camera yet");
  std::size_t channels = 0;
  if (image.encoding == "mono8") channels = 1;
  if (image.encoding == "bgr8" || image.encoding == "rgb8") channels = 3;
  if (channels == 0 || (kind_ == DetectorKind::kRectangle && channels != 3)) {
    return fail(InputStatus::kBadEncoding, "encoding '" + image.encoding + "' (the " +
                                               (kind_ == DetectorKind::kRectangle ? "rectangle detector takes bgr8 or rgb8"
                                                                                  : "AprilTag detector takes mono8, bgr8 or rgb8") +
                                               ")");
  }
  if (static_cast<std::size_t>(image.step_bytes) < static_cast<std::size_t>(image.width_px) * channels) {
    return fail(InputStatus::kBadStep, "step " + std::to_string(image.step_bytes) + " < width " +
                                           std::to_string(image.width_px) + " x " + std::to_string(channels));
  }
  if (image.pixels.size() != static_cast<std::size_t>(image.height_px) * image.step_bytes) {
    return fail(InputStatus::kByteCount, std::to_string(image.pixels.size()) + " bytes for " +
                                             std::to_string(image.height_px) + " rows of " +
                                             std::to_string(image.step_bytes));
  }
  if (static_cast<int>(image.width_px) != model_->width_px || static_cast<int>(image.height_px) != model_->height_px) {
    return fail(InputStatus::kSizeMismatch, std::to_string(image.width_px) + "x" + std::to_string(image.height_px) +
                                                " image, CameraInfo says " + std::to_string(model_->width_px) + "x" +
                                                std::to_string(model_->height_px));
  }
  return InputStatus::kOk;
}

FrameOutcome FeatureCore::process(const msg::Image& image) {
  FrameOutcome out;
  out.status = checkImage(image, &out.detail);
  if (out.status != InputStatus::kOk) return out;

  const int type = image.encoding == "mono8" ? CV_8UC1 : CV_8UC3;
  // A view of the message's pixels: no copy (the detectors only read).
  const cv::Mat view(static_cast<int>(image.height_px), static_cast<int>(image.width_px), type,
                     const_cast<std::uint8_t*>(image.pixels.data()), image.step_bytes);
  cv::Mat bgr;
  const cv::Mat* input = &view;
  if (image.encoding == "rgb8") {
    cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
    input = &bgr;
  }

  const auto start = std::chrono::steady_clock::now();
  const vision::DetectionResult result =
      kind_ == DetectorKind::kAprilTag ? apriltag_.detect(*input, *model_) : rectangle_.detect(*input, *model_);
  out.detect_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  if (!result.ok()) {
    out.status = InputStatus::kDetectorRejected;
    out.detail = result.reason;
    return out;
  }

  out.features.camera_id = image.camera_id;
  out.features.vehicle_id = image.vehicle_id;
  out.features.stamp_ns = image.stamp_ns;
  out.features.sequence_number = image.sequence_number;
  out.features.targets.reserve(result.detections.size());
  for (const vision::TargetDetection& d : result.detections)
    if (auto obs = runtime::observationOf(d)) out.features.targets.push_back(std::move(*obs));
  return out;
}

}  // namespace daisy::feature
