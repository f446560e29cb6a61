#pragma once
/// Every ground vehicle of a scenario played in-process at its cameras' rate: render (vision::Renderer,
/// the scenario's noise) -> detect (vision::StreamAprilTagDetector) -> homography core -> fusion core, one pair
/// of cores per vehicle, the target estimates each fusion core publishes handed to every other core as
/// daisy/map/targets would; a vehicle whose scenario gives wheel odometry hands its core a sample at each
/// frame time (sim::WheelOdometrySim, as the simulator publishes it). Records the error of every pose the
/// fusion cores publish against the truth.
/// DAISY_REPLAY_TRACE=1 prints every published pose more than 5 cm off (with what it rests on) and every
/// map estimate more than 1 cm off when it changes, and at the end every estimated target's error
/// against its covariance (independent and common parts, per axis in σ).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "fusion/fusion_core.hpp"
#include "fusion_test_support.hpp"
#include "geometry/rotation.hpp"
#include "homography/homography_core.hpp"
#include "mapping/target_map.hpp"
#include "runtime/detection_message.hpp"
#include "runtime/localization_messages.hpp"
#include "sim/wheel_odometry.hpp"
#include "vision/renderer.hpp"
#include "vision/stream_detector.hpp"

namespace daisy::services::fusion::testing {

constexpr std::int64_t kReplayEpoch = 1'700'000'000'000'000'000;

/// Errors of one stream of poses.
struct PoseErrors {
  double sum_position2 = 0, sum_rotation2 = 0, max_position_m = 0, max_rotation_rad = 0, worst_t_s = 0;
  double sum_nees = 0;
  /// The largest position error in units of the pose's own position σ (√ trace of its position block).
  double max_position_sigmas = 0;
  /// Poses further off than three times that σ.
  int beyond_3_sigma = 0;
  int count = 0, nees_count = 0;
  void add(double t_s, const VehicleEstimate& estimate, const Pose& truth) {
    const double e_p = (estimate.T_G_V.translation() - truth.translation()).norm();
    const double e_r = geometry::rotationAngle(estimate.T_G_V.linear() * truth.linear().transpose());
    sum_position2 += e_p * e_p;
    sum_rotation2 += e_r * e_r;
    if (e_p > max_position_m) worst_t_s = t_s;
    max_position_m = std::max(max_position_m, e_p);
    max_rotation_rad = std::max(max_rotation_rad, e_r);
    const double sigma = std::sqrt(estimate.covariance.topLeftCorner<3, 3>().trace());
    if (sigma > 0) {
      max_position_sigmas = std::max(max_position_sigmas, e_p / sigma);
      beyond_3_sigma += e_p > 3 * sigma;
    }
    ++count;
    // NEES over the ground vehicle's degrees of freedom (x, y, yaw).
    const mapping::Vector6 e = mapping::poseDifference(estimate.T_G_V, truth);
    const Eigen::Vector3d e3(e(0), e(1), e(5));
    const int axes[3] = {0, 1, 5};
    Eigen::Matrix3d C;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) C(i, j) = estimate.covariance(axes[i], axes[j]);
    if (C.determinant() > 0) {
      sum_nees += e3.dot(C.ldlt().solve(e3));
      ++nees_count;
    }
  }
  double positionRmse() const { return count ? std::sqrt(sum_position2 / count) : 0; }
  double rotationRmseDeg() const { return count ? std::sqrt(sum_rotation2 / count) * 180 / M_PI : 0; }
  double meanNees() const { return nees_count ? sum_nees / nees_count : 0; }
};

struct TargetFigure {
  std::string id;
  std::string vehicle;  ///< whose map
  bool surveyed = false;
  int sightings = 0;    ///< frames of this vehicle in which it was detected
  mapping::TargetStatus status = mapping::TargetStatus::kUnknown;
  double error_m = 0;
  /// NEES of the estimate over all six axes against the truth (0 for surveyed or unestimated targets).
  double nees = 0;
  int depth = 0;
};

struct VehicleFigures {
  std::string id;
  int instants = 0;
  PoseErrors measured;  ///< primary, measured
  PoseErrors coasted;   ///< primary, coasted
  PoseErrors rig, seed; ///< the estimators' own streams
  std::map<std::string, int> counters;
  double first_pose_t_s = -1;  ///< of the first measured primary pose
  bool odometry = false;
  /// The longest time without a measured pose that ended in one (coasted or not), and the worst
  /// correction of a measured pose after coasted ones (m).
  double longest_unfixed_s = 0, worst_recovery_m = 0;
  /// Loop closures taken, and the longest optimisation (s).
  int loop_closures = 0;
  double longest_loop_closure_s = 0;
};

/// One target of the fleet's fused map (mapping/fused_map.hpp) at the end of a replay.
struct FusedFigure {
  std::string id;
  mapping::TargetStatus status = mapping::TargetStatus::kUnknown;
  double error_m = 0;
  double nees = 0;  ///< over all six axes against the truth
  int records = 0, conflicts = 0;
};

struct ReplayFigures {
  std::vector<VehicleFigures> vehicles;
  std::vector<TargetFigure> targets;
  /// Each vehicle's fused-map digest at the end (equal when every record reached every vehicle).
  std::vector<std::uint64_t> fleet_digests;
  /// The first vehicle's fused map: every estimated target that is not surveyed.
  std::vector<FusedFigure> fused;
  int frames = 0;
  /// The worst error of any measured pose any core published (primary or the other estimator's stream).
  double worst_position_m = 0, worst_rotation_rad = 0;
  std::string worst_where;
};

/// Plays the ground vehicles of `site` with `primary` as each fusion core's primary estimator, every
/// `stride`-th frame, with `loop_closure` (the default options when not given); flushes every core at the end.
inline ReplayFigures replayGround(const scenario::Scenario& site, Estimator primary, int stride = 1,
                                  std::optional<localization::LoopClosureOptions> loop_closure = std::nullopt) {
  struct Vehicle {
    const scenario::Vehicle* scenario;
    FusionCore fusion;
    homography::HomographyCore homography;
    std::optional<sim::WheelOdometrySim> odometry;
  };
  std::vector<Vehicle> vehicles;
  for (const auto& v : site.vehicles) {
    if (v.kind != scenario::VehicleKind::kGround) continue;
    FusionOptions options = fusionOptionsFor(site, v.id, primary);
    if (loop_closure) options.loop_closure = *loop_closure;
    vehicles.push_back(Vehicle{&v, FusionCore(options, localization::siteTargets(site)),
                               homography::HomographyCore(homography::coreOptionsFor(site, v.id, 2.0),
                                                          localization::siteTargets(site)),
                               std::nullopt});
    if (v.odometry) vehicles.back().odometry.emplace(v, runtime::stableId("sim/odometry/" + v.id));
    for (const auto& c : v.cameras) {
      if (vehicles.back().fusion.onCameraInfo(cameraInfo(v, c)) != localization::CameraDecision::kAccepted)
        throw std::runtime_error("camera " + c.id + " refused");
      vehicles.back().homography.setCamera(cameraInfo(v, c));
    }
  }
  // Every vehicle's frame times, merged.
  std::vector<std::pair<double, std::size_t>> events;
  for (std::size_t i = 0; i < vehicles.size(); ++i) {
    const auto& v = *vehicles[i].scenario;
    const double rate = v.cameras.at(0).rate_hz;
    for (int k = 0; k / rate <= v.trajectory.back().t_s; k += stride) events.emplace_back(k / rate, i);
  }
  std::stable_sort(events.begin(), events.end(), [](const auto& a, const auto& b) { return a.first < b.first; });

  vision::Renderer renderer(site.targets, vision::renderOptionsFrom(site.noise));
  std::map<std::string, vision::StreamAprilTagDetector> detectors;  // one per camera stream, as daisy-feature
  ReplayFigures figures;
  figures.vehicles.resize(vehicles.size());
  const bool trace = std::getenv("DAISY_REPLAY_TRACE") != nullptr;
  std::map<std::uint64_t, std::string> names;  // target and camera ids, for the trace
  for (const auto& t : site.targets) names[targetIdOf(t)] = t.id;
  for (const auto& v : site.vehicles)
    for (const auto& c : v.cameras) names[runtime::stableId(c.id)] = c.id;
  const auto nameOf = [&](std::uint64_t id) { return names.count(id) ? names.at(id) : std::to_string(id); };
  std::vector<std::map<std::uint64_t, int>> sightings(vehicles.size());  // per vehicle
  auto record = [&](PoseErrors& errors, const std::string& where, double t, const VehicleEstimate& e, const Pose& truth) {
    errors.add(t, e, truth);
    if (e.coasted_ns > 0) return;  // coasted poses: PoseErrors of their own
    const double e_p = (e.T_G_V.translation() - truth.translation()).norm();
    const double e_r = geometry::rotationAngle(e.T_G_V.linear() * truth.linear().transpose());
    if (e_p > figures.worst_position_m) {
      figures.worst_position_m = e_p;
      char text[96];
      std::snprintf(text, sizeof text, "%s at %.2f s", where.c_str(), t);
      figures.worst_where = text;
    }
    figures.worst_rotation_rad = std::max(figures.worst_rotation_rad, e_r);
  };
  // What a core produced: figures, and its changed targets published to every core.
  const auto handle = [&](Vehicle& vehicle, VehicleFigures& vf, std::int64_t stamp,
                          const std::vector<InstantResult>& results) {
    for (const auto& r : results) {
      ++vf.instants;
      for (const auto& c : r.counters) ++vf.counters[c];
      if (r.loop_closure && !r.loop_closure->rejected) {
        ++vf.loop_closures;
        vf.longest_loop_closure_s = std::max(vf.longest_loop_closure_s, r.loop_closure->graph.seconds);
      }
      if (r.recovery) {
        vf.longest_unfixed_s = std::max(vf.longest_unfixed_s, static_cast<double>(r.recovery->since_fix_ns) * 1e-9);
        vf.worst_recovery_m = std::max(vf.worst_recovery_m, r.recovery->correction_m);
      }
      const FusionOptions& o = vehicle.fusion.options();
      for (const auto& p : r.poses) {
        const double t_pose = static_cast<double>(r.stamp_ns - kReplayEpoch) * 1e-9;
        const Pose at = scenario::vehiclePoseAt(*vehicle.scenario, t_pose);
        const std::string where = vf.id + (p.source_id == o.source_id ? "" : p.source_id == o.rig_source_id ? " rig" : " seed");
        PoseErrors& errors = p.source_id == o.rig_source_id   ? vf.rig
                             : p.source_id == o.seed_source_id ? vf.seed
                             : p.estimate.coasted_ns > 0        ? vf.coasted
                                                                : vf.measured;
        record(errors, where + (p.estimate.coasted_ns > 0 ? " coasted" : ""), t_pose, p.estimate, at);
        if (&errors == &vf.measured && vf.first_pose_t_s < 0) vf.first_pose_t_s = t_pose;
        const double e_p = (p.estimate.T_G_V.translation() - at.translation()).norm();
        if (trace && e_p > 0.05) {
          std::printf("trace %s%s t=%.3f error %.1f mm sigma %.1f mm depth %d, targets (camera):", where.c_str(),
                      p.estimate.coasted_ns > 0 ? " coasted" : "", t_pose, e_p * 1e3,
                      std::sqrt(p.estimate.covariance.topLeftCorner<3, 3>().trace()) * 1e3, p.estimate.depth);
          for (const auto& s : p.estimate.sources) std::printf(" %s (%s)", nameOf(s.target_id).c_str(), nameOf(s.camera_id).c_str());
          std::printf("\n");
        }
      }
      for (auto id : r.changed_targets) {
        const auto e = publishedEstimate(vehicle.fusion, id, stamp);
        if (!e) continue;
        const auto external = runtime::toExternalEstimate(*e);
        const auto* entry = vehicle.fusion.map().find(id);
        for (const auto& target : site.targets) {
          if (!trace || targetIdOf(target) != id) continue;
          const double error = (entry->T_G_T.translation() - target.T_G_T.translation()).norm();
          const double rotation = geometry::rotationAngle(entry->T_G_T.linear() * target.T_G_T.linear().transpose());
          if (error > 0.01)
            std::printf("trace %s map t=%.3f %s %s error %.1f mm %.2f deg, %d observations, depth %d, sigma %.1f mm\n",
                        vf.id.c_str(), static_cast<double>(stamp - kReplayEpoch) * 1e-9, target.id.c_str(), mapping::toString(entry->status), error * 1e3,
                        rotation * 180 / M_PI, entry->observation_count, entry->depth, entry->positionSigma() * 1e3);
        }
        vehicle.fusion.recordPublished(id, external);
        for (auto& other : vehicles) {
          other.homography.setTarget(id, external);
          if (&other != &vehicle) other.fusion.onMapTarget(id, external);
        }
      }
    }
  };
  for (const auto& [t, index] : events) {
    Vehicle& vehicle = vehicles[index];
    VehicleFigures& vf = figures.vehicles[index];
    vf.id = vehicle.scenario->id;
    vf.odometry = vehicle.odometry.has_value();
    const std::int64_t stamp = kReplayEpoch + static_cast<std::int64_t>(std::llround(t * 1e9));
    if (vehicle.odometry) {
      const msg::Odometry sample = vehicle.odometry->sampleAt(stamp, scenario::vehiclePoseAt(*vehicle.scenario, t));
      vehicle.fusion.onOdometry(sample.vehicle_id, runtime::toOdometrySample(sample));
    }
    std::vector<localization::FrameObservations> frames;
    for (const auto& camera : vehicle.scenario->cameras) {
      const auto frame = renderer.render(*vehicle.scenario, camera, t);
      const auto detections = detectors[camera.id].detect(frame.image, camera.intrinsics);
      if (!detections.ok()) throw std::runtime_error(detections.reason);
      ++figures.frames;
      msg::FrameFeatures f;
      f.camera_id = runtime::stableId(camera.id);
      f.vehicle_id = runtime::stableId(vehicle.scenario->id);
      f.stamp_ns = stamp;
      f.sequence_number = static_cast<std::uint64_t>(std::llround(t * camera.rate_hz));
      for (const auto& d : detections.detections) {
        const auto o = runtime::observationOf(d);  // as the feature service publishes it
        if (!o) continue;
        f.targets.push_back(*o);
        ++sightings[index][o->target_id];
      }
      frames.push_back(runtime::toFrameObservations(f));
    }
    std::vector<localization::StampedHomography> homographies;
    for (const auto& f : frames)
      for (auto& e : vehicle.homography.processFrame(f).estimates) homographies.push_back(std::move(e));
    for (const auto& f : frames) vehicle.fusion.onFeatures(f, stamp);
    for (const auto& e : homographies) vehicle.fusion.onHomography(e, stamp);
    handle(vehicle, vf, stamp, vehicle.fusion.poll(stamp));
  }
  for (std::size_t i = 0; i < vehicles.size(); ++i) {
    const auto results = vehicles[i].fusion.flush();
    handle(vehicles[i], figures.vehicles[i], results.empty() ? 0 : results.back().stamp_ns, results);
  }
  for (std::size_t i = 0; i < vehicles.size(); ++i) {
    const Vehicle& vehicle = vehicles[i];
    for (const auto& target : site.targets) {
      const auto id = targetIdOf(target);
      const auto* e = vehicle.fusion.map().find(id);
      TargetFigure tf{target.id, vehicle.scenario->id, target.surveyed, sightings[i][id], mapping::TargetStatus::kUnknown, 0};
      if (e) {
        tf.status = e->status;
        tf.error_m = (e->T_G_T.translation() - target.T_G_T.translation()).norm();
        tf.depth = e->depth;
        const mapping::Vector6 d = mapping::poseDifference(e->T_G_T, target.T_G_T);
        if (!target.surveyed && e->covariance.determinant() > 0) tf.nees = d.dot(e->covariance.ldlt().solve(d));
        if (trace && !target.surveyed && e->covariance.determinant() > 0) {
          const Matrix6 independent = e->information.inverse();
          std::printf("trace %s target %s depth %d, %d observations: error %.3f mm %.4f deg, sigma %.3f mm "
                      "(independent %.3f, common %.3f), NEES %.1f\n",
                      vehicle.scenario->id.c_str(), target.id.c_str(), e->depth, e->observation_count, d.head<3>().norm() * 1e3,
                      d.tail<3>().norm() * 180 / M_PI, std::sqrt(e->covariance.topLeftCorner<3, 3>().trace()) * 1e3,
                      std::sqrt(independent.topLeftCorner<3, 3>().trace()) * 1e3,
                      std::sqrt(e->common_covariance.topLeftCorner<3, 3>().trace()) * 1e3, tf.nees);
          std::printf("trace   per axis error/sigma:");
          for (int a = 0; a < 6; ++a) std::printf(" %.1f", d(a) / std::sqrt(e->covariance(a, a)));
          std::printf("\n");
        }
      }
      figures.targets.push_back(tf);
    }
    figures.fleet_digests.push_back(vehicle.fusion.map().fleet().digest());
  }
  if (!vehicles.empty()) {
    const mapping::FusedMap& fleet = vehicles.front().fusion.map().fleet();
    for (const auto& target : site.targets) {
      const mapping::FusedTarget* f = fleet.find(targetIdOf(target));
      if (target.surveyed || !f || f->status == mapping::TargetStatus::kUnknown) continue;
      FusedFigure ff{target.id, f->status, 0, 0, static_cast<int>(f->roles.size()), f->conflicts()};
      const mapping::Vector6 d = mapping::poseDifference(f->T_G_T, target.T_G_T);
      ff.error_m = d.head<3>().norm();
      ff.nees = d.dot(f->covariance.ldlt().solve(d));
      figures.fused.push_back(ff);
    }
  }
  return figures;
}

}  // namespace daisy::services::fusion::testing
