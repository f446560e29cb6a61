#include "fusion/uav_node.hpp"

#include <chrono>
#include <map>
#include <mutex>
#include <stdexcept>

#include "fusion/uav_core.hpp"
#include "runtime/localization_messages.hpp"
#include "runtime/rate_limited_log.hpp"
#include "runtime/stream_clock.hpp"

namespace daisy::services::fusion {

int runUavFusion(runtime::Service& service, const UavNodeOptions& options) {
  const scenario::Scenario& scenario = service.requireScenario();
  auto& log = service.log();
  auto& health = service.health();
  const localization::UavSiteResult site = localization::uavSiteFrom(scenario, options.vehicle, nullptr);
  if (!site.site) throw std::runtime_error(site.error);
  UavOptions core_options;
  core_options.max_sigma = options.max_sigma;
  core_options.level = !options.free_tilt;
  UavCore core(*site.site, core_options);
  log.info("mothership {} with camera {}: reference object {}, {} drones", options.vehicle, core.site().camera_name,
           core.site().reference_name, core.site().drones.size());

  auto participant = service.makeParticipant();
  service.startHeartbeat(participant);
  for (const char* name : {"processed.homographies", "dropped.stale"}) health.count(name, 0);
  for (const auto track : localization::kUavTracks) health.count(std::string("uav.") + localization::toString(track), 0);
  for (const auto decision : localization::kTrackDecisions)
    health.count(std::string("mothership.") + localization::toString(decision), 0);
  health.count("mothership.ambiguous", 0);
  auto error_writer = participant.createWriter<msg::UavError>(transport::topics::kUavError);
  auto pose_writer = participant.createWriter<msg::VehiclePose>(transport::topics::kVehiclePose);
  std::mutex mutex;  // the core and the writers: callbacks come from DDS threads
  std::map<std::uint64_t, runtime::StreamClock> clocks;  // by drone
  runtime::RateLimitedLog status_log;
  const auto onHomography = [&](const msg::UavHomography& h) {
    const std::lock_guard<std::mutex> lock(mutex);
    if (clocks[h.uav_id].admit(h.stamp_ns) == runtime::StampOrder::kStale) {
      health.drop("stale");
      return;
    }
    const auto start = std::chrono::steady_clock::now();
    const UavOutcome outcome = core.onHomography(runtime::toUavHomographySample(h));
    health.count("time_us.uav_total", static_cast<std::uint64_t>(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count()));
    for (const localization::UavErrorEstimate& e : outcome.errors) {
      if (!error_writer.write(runtime::toMessage(e, core.sourceId()))) health.drop("write_failed");
      health.count(std::string("uav.") + localization::toString(e.status));
      if (e.status != localization::UavTrack::kTracked && status_log.allow())
        log.info("drone {:016x}: {} ({})", e.uav_id, localization::toString(e.status), e.detail);
      health.count("latency_us.stamp_to_error_total",
                   static_cast<std::uint64_t>(std::max<std::int64_t>(0, runtime::nowNs() - e.stamp_ns) / 1000));
    }
    for (const std::string& counter : outcome.counters) health.count(counter);
    for (const UavPose& pose : outcome.poses)
      if (!pose_writer.write(runtime::toMessage(pose.estimate, pose.vehicle_id, core.sourceId(), pose.stamp_ns)))
        health.drop("write_failed");
    health.count("processed.homographies");
  };
  auto reader = participant.createReader<msg::UavHomography>(
      transport::topics::kUavHomography, [&](transport::Sample<msg::UavHomography>&& s) {
        if (s.info.valid_data && s.data.camera_id == core.site().camera_id) onHomography(s.data);
      });
  service.watchReader("uav_homography", reader);
  health.setState(msg::ServiceState::kRunning);
  service.waitForStop();
  return 0;
}

}  // namespace daisy::services::fusion
