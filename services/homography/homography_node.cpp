#include "homography/homography_node.hpp"

#include <utility>

#include "runtime/localization_messages.hpp"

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

void HomographyNode::count(const runtime::CountedEvent& event, const std::string& detail) {
  const std::string& counter = event.counter;
  service_.health().count(counter);
  if (!event.dropped) return;
  const auto now = std::chrono::steady_clock::now();
  auto& last = last_log_[counter];
  if (last.time_since_epoch().count() != 0 && now - last < std::chrono::seconds(1)) return;
  last = now;
  service_.log().warn("{} ({}; {} so far)", counter, detail, service_.health().value(counter));
}

void HomographyNode::onFeatures(const msg::FrameFeatures& frame) {
  std::lock_guard<std::mutex> lock(mutex_);
  const FrameResult result = core_.processFrame(runtime::toFrameObservations(frame), runtime::nowNs());
  const std::string detail =
      "camera " + std::to_string(frame.camera_id) + ", stamp " + std::to_string(frame.stamp_ns);
  for (const runtime::CountedEvent& event : countedEvents(result)) count(event, detail);
  if (!result.estimates.empty() && first_frame_logged_.insert(frame.camera_id).second)
    service_.log().info("first homographies from camera {} (stamp {:.1f} ms ago)", frame.camera_id,
                        static_cast<double>(runtime::nowNs() - frame.stamp_ns) * 1e-6);
  for (const auto& estimate : result.estimates) {
    if (writer_.write(runtime::toMessage(estimate))) {
      service_.health().count("published.homographies");
    } else {
      count({"dropped.write_failed", true}, detail);
    }
  }
}

void HomographyNode::onCameraInfo(const msg::CameraInfo& info) {
  std::lock_guard<std::mutex> lock(mutex_);
  const localization::CameraDecision decision = core_.setCamera(runtime::toCalibration(info));
  count(runtime::countedEvent(decision), "camera '" + info.camera_name + "'");
  if (decision == localization::CameraDecision::kAccepted)
    service_.log().info("camera '{}' ({}): fx {} fy {} cx {} cy {}", info.camera_name, info.camera_id,
                        info.fx_px, info.fy_px, info.cx_px, info.cy_px);
}

void HomographyNode::onTarget(const msg::TargetEstimate& estimate) {
  std::lock_guard<std::mutex> lock(mutex_);
  const bool was_calibrated = core_.calibratedPose(estimate.target_id).has_value();
  const MapRecordDecision decision =
      core_.setTarget(estimate.target_id, runtime::toExternalEstimate(estimate));
  const std::string detail =
      "target '" + estimate.target_name + "' from source " + std::to_string(estimate.source_id);
  count(runtime::countedEvent(decision), detail);
  if (decision != MapRecordDecision::kAccepted) return;
  const bool calibrated = core_.calibratedPose(estimate.target_id).has_value();
  if (calibrated != was_calibrated)
    service_.log().info("{}: {}", detail, calibrated ? "calibrated" : "no longer calibrated");
}

}  // namespace daisy::services::homography
