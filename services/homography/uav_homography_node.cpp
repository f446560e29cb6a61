#include "homography/uav_homography_node.hpp"

#include <chrono>
#include <mutex>
#include <stdexcept>

#include "homography/uav_homography_core.hpp"
#include "runtime/localization_messages.hpp"
#include "runtime/rate_limited_log.hpp"
#include "runtime/stream_clock.hpp"

namespace daisy::services::homography {

UavGoal loadOrRenderGoal(const scenario::Scenario& scenario, const std::string& vehicle, const std::string& goal_file) {
  UavGoalResult goal;
  if (!goal_file.empty()) {
    goal = loadGoalFile(goal_file);
    if (!goal.goal) throw std::runtime_error("--goal: " + goal.error);
    return *goal.goal;
  }
  std::string camera;
  for (const auto& v : scenario.vehicles)
    if (v.id == vehicle && !v.cameras.empty()) camera = v.cameras.front().id;
  goal = goalFromScenario(scenario, camera);
  if (!goal.goal) throw std::runtime_error("goal: " + goal.error);
  return *goal.goal;
}

int runUavHomography(runtime::Service& service, const UavHomographyNodeOptions& options) {
  const scenario::Scenario& scenario = service.requireScenario();
  auto& log = service.log();
  auto& health = service.health();
  UavGoal goal = loadOrRenderGoal(scenario, options.vehicle, options.goal_file);
  const localization::GoalContents contents = contentsOf(goal);
  const localization::UavSiteResult site = localization::uavSiteFrom(scenario, options.vehicle, &contents);
  if (!site.site) throw std::runtime_error(site.error);
  log.info("goal: {} ({} targets)", goal.source, goal.targets.size());
  const UavHomographyCore core(*site.site, std::move(goal));
  const auto& p = core.referenceInGoal().translation();
  log.info("mothership {} with camera {}: reference object {} at ({:.3f}, {:.3f}, {:.3f}) m in I_R, {} drones",
           options.vehicle, core.site().camera_name, core.site().reference_name, p.x(), p.y(), p.z(),
           core.site().drones.size());

  auto participant = service.makeParticipant();
  service.startHeartbeat(participant);
  for (const char* name : {"processed.frames", "dropped.stale"}) health.count(name, 0);
  for (const auto track : localization::kUavTracks) health.count(std::string("uav.") + localization::toString(track), 0);
  auto writer = participant.createWriter<msg::UavHomography>(transport::topics::kUavHomography);
  std::mutex mutex;  // the writer and the stamp: callbacks come from DDS threads
  runtime::StreamClock clock;
  runtime::RateLimitedLog status_log;
  const auto onFeatures = [&](const msg::FrameFeatures& features) {
    const std::lock_guard<std::mutex> lock(mutex);
    if (clock.admit(features.stamp_ns) == runtime::StampOrder::kStale) {
      health.drop("stale");
      return;
    }
    const auto start = std::chrono::steady_clock::now();
    const std::vector<localization::UavHomographySample> samples = core.onFeatures(runtime::toFrameObservations(features));
    health.count("time_us.uav_total", static_cast<std::uint64_t>(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count()));
    for (const localization::UavHomographySample& h : samples) {
      if (!writer.write(runtime::toMessage(h))) health.drop("write_failed");
      health.count(std::string("uav.") + localization::toString(h.status));
      if (h.status != localization::UavTrack::kTracked && status_log.allow())
        log.info("drone {:016x}: {} ({})", h.uav_id, localization::toString(h.status), h.detail);
    }
    health.count("processed.frames");
  };
  auto reader = participant.createReader<msg::FrameFeatures>(
      transport::topics::kFeatures, [&](transport::Sample<msg::FrameFeatures>&& s) {
        if (s.info.valid_data && s.data.camera_id == core.site().camera_id) onFeatures(s.data);
      });
  service.watchReader("features", reader);
  health.setState(msg::ServiceState::kRunning);
  service.waitForStop();
  return 0;
}

}  // namespace daisy::services::homography
