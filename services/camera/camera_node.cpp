#include "camera/camera_node.hpp"

#include <chrono>
#include <map>
#include <mutex>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "camera/camera_core.hpp"
#include "runtime/stream_clock.hpp"
#include "runtime/latest_slot.hpp"

namespace daisy::camera {

namespace {

/// What to do once a source ended: 0 to exit, or keep heartbeating until stopped.
int endOfSource(runtime::Service& service, const CameraOptions& options, const std::string& what) {
  if (options.on_end == "wait") {
    service.log().info("{}; waiting (--on-end wait)", what);
    service.health().setState(msg::ServiceState::kDegraded, what);
    service.waitForStop();
  } else {
    service.log().info("{}; exiting (--on-end exit)", what);
  }
  return 0;
}

int runSynthetic(runtime::Service& service, const CameraOptions& options, SyntheticCamera& synthetic,
                 transport::Writer<msg::Image>& image_writer, transport::Participant& participant) {
  auto& health = service.health();
  auto& log = service.log();
  runtime::LatestSlot<msg::SimTruth> mailbox;
  // Targets riding on vehicles (drones): their latest truth, drawn with the next frame. The simulator
  // writes a tick's targets before its cameras, so a frame shows them where they were at its stamp.
  std::mutex moved_mutex;
  std::map<std::size_t, msg::Pose> moved;
  auto truth_reader = participant.createReader<msg::SimTruth>(
      transport::topics::kSimTruth, [&](transport::Sample<msg::SimTruth>&& sample) {
        if (!sample.info.valid_data) return;
        if (const auto index = synthetic.mountedTargetOf(sample.data)) {
          std::lock_guard<std::mutex> lock(moved_mutex);
          moved[*index] = sample.data.T_G_E;
          return;
        }
        if (!synthetic.isOwnTruth(sample.data)) return;
        health.count("received.truth");
        if (mailbox.put(std::move(sample.data))) health.drop("behind");
      });
  service.watchReader("truth", truth_reader);
  health.count("published.frames", 0);
  health.count("dropped.behind", 0);
  health.setState(msg::ServiceState::kRunning);
  log.info("camera {} renders from daisy/sim/truth ({})", options.camera, encodingName(synthetic.encoding()));

  std::uint64_t sequence = 0;
  runtime::StreamClock truth_clock;
  while (!service.stopRequested()) {
    auto truth = mailbox.take(std::chrono::milliseconds(200));
    if (!truth) continue;
    const std::int64_t previous_ns = truth_clock.last();
    const runtime::StampOrder order = truth_clock.admit(truth->stamp_ns);
    if (order == runtime::StampOrder::kStale) {
      health.drop("stale_truth");
      continue;
    }
    if (order == runtime::StampOrder::kRestarted) {
      health.count("restarts.truth_clock");
      log.warn("truth clock went back by {:.3f} s (simulator restarted?); following it",
               static_cast<double>(previous_ns - truth->stamp_ns) * 1e-9);
    }
    {
      std::lock_guard<std::mutex> lock(moved_mutex);
      for (const auto& [index, pose] : moved) synthetic.moveTarget(index, pose);
      moved.clear();
    }
    const auto start = std::chrono::steady_clock::now();
    vision::RenderedFrame frame = synthetic.render(*truth);
    const double render_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    msg::Image image = toImageMessage(frame.image, synthetic.encoding(), synthetic.camera(), truth->stamp_ns, ++sequence);
    if (!image_writer.write(std::move(image))) {
      health.drop("write_failed");
      continue;
    }
    health.count("published.frames");
    health.count("time_us.render_total", static_cast<std::uint64_t>(render_us));
    log.debug("frame {} stamp {}: {} targets drawn, render {:.0f} us, stamp to publish {:.0f} us", sequence,
              truth->stamp_ns, frame.targets.size(), render_us,
              static_cast<double>(runtime::nowNs() - truth->stamp_ns) * 1e-3);
  }
  mailbox.close();
  return 0;
}

int runFrameSource(runtime::Service& service, const CameraOptions& options, FrameSource& source,
                   const CameraSetup& camera, Encoding encoding, transport::Writer<msg::Image>& image_writer) {
  auto& health = service.health();
  auto& log = service.log();
  double fps = options.fps > 0 ? options.fps : source.nativeFps();
  const bool is_folder = source.describe().rfind("folder", 0) == 0;
  if (fps <= 0 && is_folder) fps = 10.0;
  const auto period = fps > 0 ? std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / fps)) : std::chrono::nanoseconds(0);
  health.count("published.frames", 0);
  health.setState(msg::ServiceState::kRunning);
  log.info("camera {} reads {} at {}", options.camera, source.describe(), fps > 0 ? fmt::format("{:.1f} fps", fps) : std::string("its own pace"));

  std::uint64_t sequence = 0;
  auto next_capture = std::chrono::steady_clock::now();
  std::uint64_t unreadable_counted = 0;
  while (!service.stopRequested()) {
    if (period.count() > 0) {
      const auto wait = next_capture - std::chrono::steady_clock::now();
      if (wait.count() > 0 && service.waitForStop(wait)) break;
      next_capture += period;
    }
    std::optional<cv::Mat> frame = source.read();
    const std::int64_t stamp_ns = runtime::nowNs();
    if (source.unreadable() > unreadable_counted) {
      health.drop("unreadable", source.unreadable() - unreadable_counted);
      unreadable_counted = source.unreadable();
    }
    if (!frame) {
      const std::string problem = source.problem();
      if (!problem.empty()) log.error("{}", problem);
      return endOfSource(service, options,
                         problem.empty() ? source.describe() + " ended after " + std::to_string(sequence) + " frames"
                                         : source.describe() + " failed");
    }
    if (frame->cols != camera.model.width_px || frame->rows != camera.model.height_px) {
      health.drop("size_mismatch");
      log.warn("frame of {}x{} does not match the camera's {}x{}; dropped", frame->cols, frame->rows,
               camera.model.width_px, camera.model.height_px);
      continue;
    }
    if (!image_writer.write(toImageMessage(*frame, encoding, camera, stamp_ns, ++sequence))) {
      health.drop("write_failed");
      continue;
    }
    health.count("published.frames");
  }
  return 0;
}

}  // namespace

CameraPlan planCamera(const scenario::Scenario* scenario, const std::string& scenario_path, const CameraOptions& options) {
  CameraPlan plan;
  const SourceParse parsed = parseSource(options.source);
  if (!parsed.spec) {
    plan.problem = parsed.problem;
    return plan;
  }
  if (scenario == nullptr) {
    plan.problem = "--scenario FILE is required (the camera's intrinsics and mounting)";
    return plan;
  }
  plan.camera = findCamera(*scenario, options.camera);
  if (!plan.camera) {
    plan.problem = "--camera: no camera '" + options.camera + "' in " + scenario_path;
    return plan;
  }
  plan.encoding = options.encoding == "auto" ? defaultEncoding(*scenario)
                  : options.encoding == "bgr8" ? Encoding::kBgr8
                                               : Encoding::kMono8;
  if (parsed.spec->kind != SourceKind::kSynthetic) {
    plan.source = openFrameSource(*parsed.spec, plan.encoding, plan.problem);
    if (!plan.source) plan.camera.reset();
  }
  return plan;
}

int runCamera(runtime::Service& service, const CameraOptions& options, const CameraSetup& camera, Encoding encoding,
              std::unique_ptr<FrameSource> source) {
  const scenario::Scenario& scenario = service.requireScenario();
  auto participant = service.makeParticipant();
  service.startHeartbeat(participant);
  auto info_writer = participant.createWriter<msg::CameraInfo>(transport::topics::kCameraInfo);
  auto image_writer = participant.createWriter<msg::Image>(transport::topics::image(options.camera),
                                                           transport::qosProfile(transport::QosProfile::kSensorData));
  if (!info_writer.write(cameraInfoFrom(camera, runtime::nowNs()))) service.health().drop("write_failed");

  if (source) return runFrameSource(service, options, *source, camera, encoding, image_writer);
  SyntheticCamera synthetic(scenario, camera, encoding);
  return runSynthetic(service, options, synthetic, image_writer, participant);
}

}  // namespace daisy::camera
