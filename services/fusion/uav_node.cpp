#include "fusion/uav_node.hpp"

#include <chrono>
#include <stdexcept>

#include "fusion/uav_core.hpp"
#include "fusion/uav_goal.hpp"
#include "runtime/latest_slot.hpp"
#include "runtime/rate_limited_log.hpp"

namespace daisy::services::fusion {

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

int runUavFusion(runtime::Service& service, const UavNodeOptions& options) {
  const scenario::Scenario& scenario = service.requireScenario();
  auto& log = service.log();
  auto& health = service.health();
  UavGoal goal = loadOrRenderGoal(scenario, options.vehicle, options.goal_file);
  const UavSiteResult site = uavSiteFrom(scenario, options.vehicle, goal);
  if (!site.site) throw std::runtime_error(site.error);
  log.info("goal: {} ({} targets)", goal.source, goal.targets.size());
  UavOptions core_options;
  core_options.max_sigma = options.max_sigma;
  core_options.level = !options.free_tilt;
  const UavCore core(*site.site, std::move(goal), core_options);
  const auto& p = core.referenceInGoal().translation();
  log.info("mothership {} with camera {}: reference object {} at ({:.3f}, {:.3f}, {:.3f}) m in I_R, {} drones",
           options.vehicle, core.site().camera_name, core.site().reference_name, p.x(), p.y(), p.z(),
           core.site().drones.size());

  auto participant = service.makeParticipant();
  service.startHeartbeat(participant);
  for (const char* name : {"processed.frames", "uav.tracked", "uav.lost", "uav.ambiguous", "dropped.behind"})
    health.count(name, 0);
  auto error_writer = participant.createWriter<msg::UavError>(transport::topics::kUavError);
  auto pose_writer = participant.createWriter<msg::VehiclePose>(transport::topics::kVehiclePose);
  runtime::LatestSlot<msg::FrameFeatures> mailbox;
  auto features_reader = participant.createReader<msg::FrameFeatures>(
      transport::topics::kFeatures, [&](transport::Sample<msg::FrameFeatures>&& s) {
        if (!s.info.valid_data || s.data.camera_id != core.site().camera_id) return;
        if (mailbox.put(std::move(s.data))) health.drop("behind");
      });
  service.watchReader("features", features_reader);
  health.setState(msg::ServiceState::kRunning);

  runtime::RateLimitedLog status_log;
  std::int64_t last_stamp_ns = 0;
  while (!service.stopRequested()) {
    auto features = mailbox.take(std::chrono::milliseconds(200));
    if (!features) continue;
    if (features->stamp_ns <= last_stamp_ns && last_stamp_ns - features->stamp_ns < 1'000'000'000) {
      health.drop("stale");
      continue;
    }
    last_stamp_ns = features->stamp_ns;
    const auto start = std::chrono::steady_clock::now();
    const UavOutcome outcome = core.onFeatures(*features);
    health.count("time_us.uav_total", static_cast<std::uint64_t>(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count()));
    for (const msg::UavError& e : outcome.errors) {
      if (!error_writer.write(e)) health.drop("write_failed");
      switch (e.status) {
        case msg::UavStatus::kTracked: health.count("uav.tracked"); break;
        case msg::UavStatus::kLost: health.count("uav.lost"); break;
        case msg::UavStatus::kAmbiguous: health.count("uav.ambiguous"); break;
      }
      if (e.status != msg::UavStatus::kTracked && status_log.allow())
        log.info("drone {:016x}: {} ({})", e.uav_id, e.status == msg::UavStatus::kLost ? "lost" : "ambiguous", e.detail);
    }
    for (const msg::VehiclePose& pose : outcome.poses)
      if (!pose_writer.write(pose)) health.drop("write_failed");
    health.count("processed.frames");
    health.count("latency_us.stamp_to_error_total",
                 static_cast<std::uint64_t>(std::max<std::int64_t>(0, runtime::nowNs() - features->stamp_ns) / 1000));
  }
  mailbox.close();
  return 0;
}

}  // namespace daisy::services::fusion
