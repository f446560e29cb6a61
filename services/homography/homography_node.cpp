#include "homography/homography_node.hpp"

#include <utility>

namespace daisy::services::homography {

HomographyNode::HomographyNode(runtime::Service& service, transport::Participant& participant,
                               HomographyCore core)
    : service_(service),
      core_(std::move(core)),
      writer_(participant.createWriter<msg::HomographyEstimate>(transport::topics::kHomography)),
      camera_info_reader_(
          participant.createReader<msg::CameraInfo>(transport::topics::kCameraInfo,
                                                    [this](transport::Sample<msg::CameraInfo>&& s) {
                                                      if (s.info.valid_data) onCameraInfo(s.data);
                                                    })),
      target_reader_(
          participant.createReader<msg::TargetEstimate>(transport::topics::kMapTargets,
                                                        [this](transport::Sample<msg::TargetEstimate>&& s) {
                                                          if (s.info.valid_data) onTarget(s.data);
                                                        })),
      features_reader_(participant.createReader<msg::FrameFeatures>(
          transport::topics::kFeatures, [this](transport::Sample<msg::FrameFeatures>&& s) {
            if (s.info.valid_data) onFeatures(s.data);
          })) {
  service_.watchReader("features", features_reader_);
  service_.watchReader("camera_info", camera_info_reader_);
  service_.watchReader("map_targets", target_reader_);
}

void HomographyNode::count(const std::string& counter, const std::string& detail) {
  service_.health().count(counter);
  if (counter.rfind("dropped.", 0) != 0) return;
  const auto now = std::chrono::steady_clock::now();
  auto& last = last_log_[counter];
  if (last.time_since_epoch().count() != 0 && now - last < std::chrono::seconds(1)) return;
  last = now;
  service_.log().warn("{} ({}; {} so far)", counter, detail, service_.health().value(counter));
}

void HomographyNode::onFeatures(const msg::FrameFeatures& frame) {
  std::lock_guard<std::mutex> lock(mutex_);
  const FrameResult result = core_.processFrame(frame, runtime::nowNs());
  const std::string detail =
      "camera " + std::to_string(frame.camera_id) + ", stamp " + std::to_string(frame.stamp_ns);
  for (const auto& counter : result.counters) count(counter, detail);
  if (!result.estimates.empty() && first_frame_logged_.insert(frame.camera_id).second)
    service_.log().info("first homographies from camera {} (stamp {:.1f} ms ago)", frame.camera_id,
                        static_cast<double>(runtime::nowNs() - frame.stamp_ns) * 1e-6);
  for (const auto& estimate : result.estimates) {
    if (writer_.write(estimate)) {
      service_.health().count("published.homographies");
    } else {
      count("dropped.write_failed", detail);
    }
  }
}

void HomographyNode::onCameraInfo(const msg::CameraInfo& info) {
  std::lock_guard<std::mutex> lock(mutex_);
  const UpdateStatus status = core_.setCamera(info);
  switch (status) {
    case UpdateStatus::kAccepted:
      service_.health().count("accepted.camera_info");
      service_.log().info("camera '{}' ({}): fx {} fy {} cx {} cy {}", info.camera_name, info.camera_id,
                          info.fx_px, info.fy_px, info.cx_px, info.cy_px);
      break;
    case UpdateStatus::kOtherVehicle:
      service_.health().count("ignored.camera_info_other_vehicle");
      break;
    default:
      count("dropped.camera_info_invalid", "camera '" + info.camera_name + "': " + toString(status));
      break;
  }
}

void HomographyNode::onTarget(const msg::TargetEstimate& estimate) {
  std::lock_guard<std::mutex> lock(mutex_);
  const bool was_calibrated = core_.calibratedPose(estimate.target_id).has_value();
  const UpdateStatus status = core_.setTarget(estimate);
  const std::string detail =
      "target '" + estimate.target_name + "' from source " + std::to_string(estimate.source_id);
  switch (status) {
    case UpdateStatus::kAccepted: {
      service_.health().count("accepted.map_targets");
      const bool calibrated = core_.calibratedPose(estimate.target_id).has_value();
      if (calibrated != was_calibrated)
        service_.log().info("{}: {}", detail, calibrated ? "calibrated" : "no longer calibrated");
      break;
    }
    case UpdateStatus::kNotNewer:
      service_.health().count("ignored.map_target_not_newer");
      break;
    case UpdateStatus::kUnknownTarget:
      count("dropped.map_target_unknown", detail);
      break;
    default:
      count("dropped.map_target_invalid", detail + ": " + toString(status));
      break;
  }
}

}  // namespace daisy::services::homography
