#pragma once
/// The feature service's DDS side: one camera's images in, FrameFeatures out, detection on a worker
/// thread fed by a one-slot latest-frame mailbox.

#include <string>

#include "feature/feature_core.hpp"
#include "runtime/service.hpp"

namespace daisy::feature {

struct FeatureOptions {
  std::string camera;               ///< camera name (the image topic and camera id)
  std::string detector = "auto";    ///< apriltag | rectangle | auto (rectangles when the scenario has only those)
  int decimate = 1;                 ///< AprilTags: vision::AprilTagDetectorParams::decimate
};

/// Subscribes to topics::image(camera) and daisy/camera/info, publishes FrameFeatures on daisy/features
/// for every processed frame. Counters: received.frames, processed.frames, dropped.behind,
/// dropped.<InputStatus reason>, accepted.camera_info, dropped.camera_info_<reason>, time_us.detect_total,
/// latency_us.stamp_to_features_total (wall clock at publication minus image stamp).
int runFeature(runtime::Service& service, const FeatureOptions& options);

}  // namespace daisy::feature
