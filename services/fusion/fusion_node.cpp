#include "fusion/fusion_node.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "mapping/map_file.hpp"
#include "runtime/ids.hpp"
#include "runtime/localization_messages.hpp"
#include "runtime/rate_limited_log.hpp"

namespace daisy::services::fusion {
using runtime::RateLimitedLog;

int runFusion(runtime::Service& service, const FusionNodeOptions& options) {
  const scenario::Scenario& site = service.requireScenario();
  const Estimator primary = options.estimator == "seed" ? Estimator::kSeed : Estimator::kRig;
  FusionOptions core_options = fusionOptionsFor(site, options.vehicle, primary);
  core_options.reference_distance_m = options.reference_distance_m;
  core_options.max_position_sigma_m = options.max_position_sigma_m;
  core_options.loop_closure.enabled = options.loop_closure;
  core_options.sync.wait_timeout_ns = static_cast<std::int64_t>(options.wait_ms * 1e6);
  auto& log = service.log();
  auto& health = service.health();

  mapping::TargetMap loaded(core_options.promotion);
  if (!options.map_file.empty()) {
    mapping::MapStart start =
        mapping::loadMapForStart(options.map_file, core_options.promotion, runtime::nowNs() / 1'000'000'000);
    for (const std::string& note : start.notes) {
      log.error("map file not loaded: {}", note);
      health.count("map.load_failed");
    }
    for (const std::string& line : start.removed) log.info("map file: {}", line);
    loaded = std::move(start.map);
    if (!start.loaded_from.empty()) {
      log.info("map {}: {} targets loaded", start.loaded_from, loaded.entries().size());
    } else {
      log.info("map {}: no valid snapshot, starting from the site", options.map_file);
    }
  }
  FusionCore core(core_options, localization::siteTargets(site), loaded);
  // The site's cameras serve until their live CameraInfo arrives (a restarted service fuses at once).
  for (const auto& calibration : localization::siteCameras(site, options.vehicle)) core.onCameraInfo(calibration);
  std::mutex mutex;  // the core: DDS callbacks feed it, the worker estimates
  std::condition_variable wake;
  bool input_arrived = false;
  RateLimitedLog drop_log;
  RateLimitedLog track_log;

  // Every input's decision is counted under the name its enum gives ("accepted.<topic>",
  // "ignored.<reason>", "dropped.<reason>"); drops are logged at a limited rate.
  auto offer = [&](const std::string& topic, auto&& apply) {
    std::string counter;
    bool accepted = false, dropped = false;
    {
      std::lock_guard<std::mutex> lock(mutex);
      const auto decision = apply();
      counter = runtime::counterName(decision, topic);
      accepted = runtime::isAccepted(decision);
      dropped = runtime::isDropped(decision);
      if (accepted) input_arrived = true;
    }
    health.count(counter);
    if (accepted) {
      wake.notify_one();
    } else if (dropped && drop_log.allow()) {
      log.warn("a {} sample: {}", topic, counter);
    }
  };

  auto participant = service.makeParticipant();
  service.startHeartbeat(participant);
  for (const char* name : {"processed.instants", "processed.poses", "dropped.stale", "dropped.unknown_target",
                           "dropped.unknown_camera", "dropped.future_stamp"}) {
    health.count(name, 0);
  }
  for (const auto decision : localization::kTrackDecisions) {
    health.count(trackCounter(decision), 0);
    health.count(trackCounter(decision, otherEstimator(core_options.primary)), 0);
  }
  for (const auto event : {InstantEvent::kCoastedPose, InstantEvent::kRecovered, InstantEvent::kDisagreeingRig,
                           InstantEvent::kDisagreeingSeed}) health.count(toString(event), 0);
  health.count(std::string("chain.") + localization::toString(localization::ChainEvent::kAmbiguous), 0);
  health.count("coasted.correction_mm_total", 0);  // how far the coasts were off, summed over the recoveries
  auto pose_writer = participant.createWriter<msg::VehiclePose>(transport::topics::kVehiclePose);
  auto map_writer = participant.createWriter<msg::TargetEstimate>(transport::topics::kMapTargets);

  auto info_reader = participant.createReader<msg::CameraInfo>(
      transport::topics::kCameraInfo, [&](transport::Sample<msg::CameraInfo>&& s) {
        if (!s.info.valid_data) return;
        offer("camera_info", [&] { return core.onCameraInfo(runtime::toCalibration(s.data)); });
      });
  service.watchReader("camera_info", info_reader);
  auto features_reader = participant.createReader<msg::FrameFeatures>(
      transport::topics::kFeatures, [&](transport::Sample<msg::FrameFeatures>&& s) {
        if (!s.info.valid_data) return;
        offer("features", [&] { return core.onFeatures(runtime::toFrameObservations(s.data), runtime::nowNs()); });
      });
  service.watchReader("features", features_reader);
  auto homography_reader = participant.createReader<msg::HomographyEstimate>(
      transport::topics::kHomography, [&](transport::Sample<msg::HomographyEstimate>&& s) {
        if (!s.info.valid_data) return;
        offer("homography", [&] { return core.onHomography(runtime::toStampedHomography(s.data), runtime::nowNs()); });
      });
  service.watchReader("homography", homography_reader);
  // The fleet's fused map in the heartbeat: records held, records failing the consistency gate, digest
  // (equal on every robot holding the same records). Copied out, as the last heartbeat outlives the core.
  struct FleetFigures {
    std::atomic<std::uint64_t> records{0}, conflicts{0}, digest{0};
  };
  const auto fleet_figures = std::make_shared<FleetFigures>();
  auto noteFleet = [&] {  // with the core's lock held
    const mapping::FusedMap& fleet = core.map().fleet();
    fleet_figures->records = fleet.recordCount();
    fleet_figures->conflicts = fleet.conflictCount();
    fleet_figures->digest = fleet.digest();
  };
  health.addSource([fleet_figures] {
    return std::vector<msg::Counter>{{"map.records", fleet_figures->records},
                                     {"map.conflicts", fleet_figures->conflicts},
                                     {"map.digest", fleet_figures->digest}};
  });
  RateLimitedLog conflict_log;
  auto map_reader = participant.createReader<msg::TargetEstimate>(
      transport::topics::kMapTargets, [&](transport::Sample<msg::TargetEstimate>&& s) {
        if (!s.info.valid_data) return;
        int conflicts = 0;
        offer("map_targets", [&] {
          const auto decision = core.onMapTarget(s.data.target_id, runtime::toExternalEstimate(s.data));
          const mapping::FusedTarget* fused = core.map().fleet().find(s.data.target_id);
          if (decision == InputDecision::kAccepted && fused) conflicts = fused->conflicts();
          noteFleet();
          return decision;
        });
        if (conflicts > 0 && conflict_log.allow())
          log.warn("map: target {} has {} estimates failing the consistency gate (latest from source {:016x})",
                   s.data.target_name, conflicts, s.data.source_id);
      });
  service.watchReader("map_targets", map_reader);
  auto odometry_reader = participant.createReader<msg::Odometry>(
      transport::topics::kVehicleOdometry, [&](transport::Sample<msg::Odometry>&& s) {
        if (!s.info.valid_data) return;
        offer("odometry", [&] { return core.onOdometry(s.data.vehicle_id, runtime::toOdometrySample(s.data)); });
      });
  service.watchReader("odometry", odometry_reader);

  // Map publication: every target with an estimate at start, then changed ones. Without a map file at
  // most map_publish_hz per target (a status change goes at once). With one, a record goes out only once
  // the snapshot holding it is durable (renamed and the folder fsynced): what a peer holds of this robot
  // survives a kill -9 here. Each saved snapshot publishes its entries whose revision went out before.
  std::set<std::uint64_t> dirty;
  std::map<std::uint64_t, std::pair<std::int64_t, mapping::TargetStatus>> published;  // last publish time, status
  std::map<std::uint64_t, std::uint64_t> published_revision;  // with a map file: revision last published
  std::optional<std::uint64_t> saved_revision;  // of the last snapshot written; none: write one
  bool save_failing = false;
  std::int64_t last_save_ns = 0;
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (options.map_file.empty()) {
      for (const auto& [id, entry] : core.map().entries())
        if (entry.status != mapping::TargetStatus::kUnknown) dirty.insert(id);
      saved_revision = core.map().revision();
    }
  }
  const std::int64_t publish_period_ns = static_cast<std::int64_t>(1e9 / options.map_publish_hz);
  const std::int64_t save_period_ns = static_cast<std::int64_t>(1e9 / options.map_save_hz);

  // False while the disk refuses (full, read-only): the service keeps localizing on the map it holds, says
  // so in its state and log, and saves at the next change once the disk takes it again.
  RateLimitedLog save_log;
  auto saveMap = [&](const mapping::TargetMap& map) {
    const std::string error = mapping::saveMapFile(map, options.map_file);
    if (error.empty()) {
      health.count("map.saves");
      if (save_failing) {
        save_failing = false;
        log.info("map file {} saved again", options.map_file);
        health.setState(msg::ServiceState::kRunning);
      }
      return true;
    }
    health.count("map.save_failed");
    if (!save_failing || save_log.allow()) log.error("map not saved (the robot keeps localizing; estimates wait): {}", error);
    if (!save_failing) health.setState(msg::ServiceState::kDegraded, "map not saved: " + error);
    save_failing = true;
    return false;
  };

  std::thread worker([&] {
    while (!service.stopRequested()) {
      std::vector<InstantResult> results;
      std::vector<msg::TargetEstimate> estimates;
      std::optional<mapping::TargetMap> to_save;
      double fusion_us = 0;
      {
        std::unique_lock<std::mutex> lock(mutex);
        const auto deadline = core.nextDeadline();
        const std::int64_t now = runtime::nowNs();
        std::int64_t wait_ns = 100'000'000;
        if (deadline) wait_ns = std::clamp<std::int64_t>(*deadline - now, 0, wait_ns);
        if (!dirty.empty() && options.map_file.empty()) wait_ns = std::min<std::int64_t>(wait_ns, publish_period_ns / 2);
        if (wait_ns > 0 && !input_arrived) wake.wait_for(lock, std::chrono::nanoseconds(wait_ns), [&] { return input_arrived; });
        input_arrived = false;
        const auto t0 = std::chrono::steady_clock::now();
        results = core.poll(runtime::nowNs());
        fusion_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
        const std::int64_t after = runtime::nowNs();
        if (options.map_file.empty())
          for (const auto& r : results) dirty.insert(r.changed_targets.begin(), r.changed_targets.end());
        for (auto it = dirty.begin(); it != dirty.end();) {
          const mapping::MapEntry* entry = core.map().find(*it);
          const auto last = published.find(*it);
          const bool status_changed = last == published.end() || !entry || last->second.second != entry->status;
          if (!status_changed && after - last->second.first < publish_period_ns) {
            ++it;
            continue;
          }
          if (entry && entry->status != mapping::TargetStatus::kUnknown) {
            estimates.push_back(runtime::toMessage(*entry, core.options().source_id, after));
            core.recordPublished(*it, runtime::toExternalEstimate(estimates.back()));
            published[*it] = {after, entry->status};
          }
          it = dirty.erase(it);
        }
        if (!estimates.empty()) noteFleet();
        if (!options.map_file.empty() && core.map().revision() != saved_revision && after - last_save_ns >= save_period_ns) {
          to_save = core.map();
          saved_revision = core.map().revision();
          last_save_ns = after;
        }
      }
      if (!results.empty()) health.count("time_us.fusion_total", static_cast<std::uint64_t>(fusion_us));
      for (auto& r : results) {
        for (const auto& c : r.counters) health.count(c);
        if (r.track && r.track->decision == localization::TrackDecision::kOutlier && track_log.allow())
          log.warn("stamp {}: pose gated out, d² {:.1f} from the track's prediction", r.stamp_ns, r.track->mahalanobis2);
        if (r.track && r.track->decision == localization::TrackDecision::kReinitialised)
          log.warn("stamp {}: the track restarts where {} agreeing poses put the vehicle", r.stamp_ns,
                   core_options.track.reinitialise_after);
        if (r.recovery) {
          health.count("coasted.correction_mm_total", static_cast<std::uint64_t>(std::llround(r.recovery->correction_m * 1e3)));
          log.info("stamp {}: measured again after {:.2f} s without: the coasted pose was {:.1f} cm, {:.2f} deg off",
                   r.stamp_ns, static_cast<double>(r.recovery->since_fix_ns) * 1e-9, r.recovery->correction_m * 100,
                   r.recovery->correction_rad * 180 / M_PI);
        }
        for (const auto& pose : r.poses) {
          if (!pose_writer.write(runtime::toMessage(pose.estimate, core_options.vehicle_id, pose.source_id, r.stamp_ns)))
            health.drop("write_failed");
        }
        if (!r.poses.empty()) {
          const std::int64_t latency_ns = runtime::nowNs() - r.stamp_ns;
          if (latency_ns > 0) health.count("latency_us.stamp_to_pose_total", static_cast<std::uint64_t>(latency_ns / 1000));
          log.debug("stamp {}: {} poses, {} targets changed, {:.0f} us", r.stamp_ns, r.poses.size(),
                    r.changed_targets.size(), fusion_us);
        }
      }
      for (const auto& e : estimates) {
        if (!map_writer.write(e)) health.drop("write_failed");
        log.debug("target {} {}: {} observations, revision {}", e.target_name, static_cast<int>(e.status),
                  e.observation_count, e.revision);
      }
      if (to_save && !saveMap(*to_save)) saved_revision.reset();  // try again at the next period
      if (to_save && !save_failing) {
        std::vector<msg::TargetEstimate> durable;
        const std::int64_t now = runtime::nowNs();
        for (const auto& [id, entry] : to_save->entries()) {
          if (entry.status == mapping::TargetStatus::kUnknown) continue;
          const auto it = published_revision.find(id);
          if (it != published_revision.end() && it->second == entry.revision) continue;
          durable.push_back(runtime::toMessage(entry, core_options.source_id, now));
          published_revision[id] = entry.revision;
        }
        if (!durable.empty()) {
          std::lock_guard<std::mutex> lock(mutex);
          for (const auto& e : durable) core.recordPublished(e.target_id, runtime::toExternalEstimate(e));
          noteFleet();
        }
        for (const auto& e : durable)
          if (!map_writer.write(e)) health.drop("write_failed");
      }
    }
  });

  health.setState(msg::ServiceState::kRunning);
  log.info("fusion of {} ({} vehicle), primary estimator {}, map file {}", options.vehicle,
           core_options.air_vehicle ? "air" : "ground", toString(primary),
           options.map_file.empty() ? "(none)" : options.map_file);
  service.waitForStop();
  wake.notify_all();
  worker.join();
  if (!options.map_file.empty()) {
    std::optional<mapping::TargetMap> last;
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (core.map().revision() != saved_revision) last = core.map();
    }
    if (last) saveMap(*last);
  }
  return 0;
}

}  // namespace daisy::services::fusion
