#include "feature/feature_node.hpp"

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include "runtime/ids.hpp"
#include "runtime/latest_slot.hpp"
#include "runtime/rate_limited_log.hpp"
#include "localization/site.hpp"
#include "runtime/localization_messages.hpp"

namespace daisy::feature {

using runtime::RateLimitedLog;

int runFeature(runtime::Service& service, const FeatureOptions& options) {
  const auto kind = parseDetector(options.detector, defaultDetector(service.scenario()));
  if (!kind) throw std::runtime_error("--detector: '" + options.detector + "' (apriltag, rectangle, auto)");
  const std::uint64_t camera_id = runtime::stableId(options.camera);
  auto& log = service.log();
  auto& health = service.health();

  vision::AprilTagDetectorParams apriltag;
  apriltag.decimate = options.decimate;
  FeatureCore core(camera_id, *kind, apriltag);
  std::mutex core_mutex;  // CameraInfo arrives on a DDS thread, frames are processed on the worker
  if (const auto* site = service.scenario()) {
    // The site's camera serves until the live CameraInfo arrives (a restarted service detects at once).
    for (const auto& calibration : localization::siteCameras(*site, localization::vehicleOfCamera(*site, options.camera)))
      core.offerCameraInfo(calibration);
  }
  runtime::LatestSlot<msg::Image> mailbox;
  RateLimitedLog bad_input_log, info_log;

  auto participant = service.makeParticipant();
  service.startHeartbeat(participant);
  health.count("received.frames", 0);
  health.count("processed.frames", 0);
  health.count("dropped.behind", 0);
  auto writer = participant.createWriter<msg::FrameFeatures>(transport::topics::kFeatures);

  auto info_reader = participant.createReader<msg::CameraInfo>(
      transport::topics::kCameraInfo, [&](transport::Sample<msg::CameraInfo>&& sample) {
        if (!sample.info.valid_data) return;
        localization::CameraDecision decision;
        {
          std::lock_guard<std::mutex> lock(core_mutex);
          decision = core.offerCameraInfo(runtime::toCalibration(sample.data));
        }
        health.count(runtime::counterName(decision));
        if (decision == localization::CameraDecision::kAccepted) {
          if (info_log.allow()) {
            log.info("camera info of {}: {}x{}, fx {:.1f}", sample.data.camera_name, sample.data.width_px,
                     sample.data.height_px, sample.data.fx_px);
          }
        } else if (runtime::isDropped(decision) && info_log.allow()) {
          log.warn("unusable camera info of {}: {}", sample.data.camera_name, localization::toString(decision));
        }
      });
  service.watchReader("camera_info", info_reader);

  auto image_reader = participant.createReader<msg::Image>(
      transport::topics::image(options.camera),
      [&](transport::Sample<msg::Image>&& sample) {
        if (!sample.info.valid_data) return;
        health.count("received.frames");
        if (mailbox.put(std::move(sample.data))) health.drop("behind");
      },
      transport::qosProfile(transport::QosProfile::kSensorData));
  service.watchReader("image", image_reader);

  std::thread worker([&] {
    while (!service.stopRequested()) {
      auto image = mailbox.take(std::chrono::milliseconds(200));
      if (!image) continue;
      FrameOutcome outcome;
      {
        std::lock_guard<std::mutex> lock(core_mutex);
        outcome = core.process(*image);
      }
      if (outcome.status != InputStatus::kOk) {
        health.count(runtime::counterName(outcome.status));
        if (bad_input_log.allow()) log.warn("dropped frame {}: {}: {}", image->sequence_number,
                                            toString(outcome.status), outcome.detail);
        continue;
      }
      const std::size_t seen = outcome.features.targets.size();
      if (!writer.write(std::move(outcome.features))) {
        health.drop("write_failed");
        continue;
      }
      const std::int64_t latency_ns = runtime::nowNs() - image->stamp_ns;
      health.count("processed.frames");
      health.count("time_us.detect_total", static_cast<std::uint64_t>(outcome.detect_us));
      if (latency_ns > 0) health.count("latency_us.stamp_to_features_total", static_cast<std::uint64_t>(latency_ns / 1000));
      log.debug("frame {} stamp {}: {} targets, detect {:.0f} us, stamp to features {:.0f} us",
                image->sequence_number, image->stamp_ns, seen, outcome.detect_us,
                static_cast<double>(latency_ns) * 1e-3);
    }
  });

  health.setState(msg::ServiceState::kRunning);
  log.info("detecting {} targets in {} ({})", *kind == DetectorKind::kAprilTag ? "AprilTag" : "rectangle",
           transport::topics::image(options.camera), options.camera);
  service.waitForStop();
  mailbox.close();
  worker.join();
  return 0;
}

}  // namespace daisy::feature
