#include "fusion/fusion_core.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "localization/gated_mean.hpp"
#include "localization/rig_estimator.hpp"
#include "localization/seed_estimator.hpp"
#include "runtime/ids.hpp"

namespace daisy::services::fusion {

using localization::Sighting;

const char* toString(InstantEvent event) {
  switch (event) {
    case InstantEvent::kProcessedInstant:
      return "processed.instants";
    case InstantEvent::kProcessedPose:
      return "processed.poses";
    case InstantEvent::kSkippedNoTarget:
      return "skipped.no_target";
    case InstantEvent::kSkippedNoLocalizingTarget:
      return "skipped.no_localizing_target";
    case InstantEvent::kSkippedNoEstimate:
      return "skipped.no_estimate";
    case InstantEvent::kUnknownTarget:
      return "dropped.unknown_target";
    case InstantEvent::kRigFailed:
      return "dropped.rig_failed";
    case InstantEvent::kPrimaryFromRig:
      return "fallback.primary_from_rig";
    case InstantEvent::kUncertainRig:
      return "skipped.uncertain_rig";
    case InstantEvent::kUncertainSeed:
      return "skipped.uncertain_seed";
    case InstantEvent::kDisagreeingRig:
      return "skipped.disagreeing_rig";
    case InstantEvent::kDisagreeingSeed:
      return "skipped.disagreeing_seed";
    case InstantEvent::kCoastedPose:
      return "coasted.poses";
    case InstantEvent::kRecovered:
      return "coasted.recoveries";
  }
  return "unknown";
}

std::string trackCounter(localization::TrackDecision decision, std::optional<Estimator> own_stream) {
  std::string name = "track.";
  if (own_stream) name += std::string(localization::toString(*own_stream)) + ".";
  return name + localization::toString(decision);
}

namespace {

localization::TrackOptions trackOptionsOf(const FusionOptions& options) {
  localization::TrackOptions track = options.track;
  track.planar = !options.air_vehicle;
  return track;
}

}  // namespace

FusionOptions fusionOptionsFor(const scenario::Scenario& site, const std::string& vehicle_name,
                               Estimator primary) {
  const auto vehicle = localization::siteVehicle(site, vehicle_name);
  if (!vehicle)
    throw std::invalid_argument("--vehicle: no vehicle \"" + vehicle_name + "\" in scenario " + site.name);
  FusionOptions options;
  options.vehicle_name = vehicle_name;
  options.vehicle_id = vehicle->vehicle_id;
  options.air_vehicle = vehicle->air;
  options.primary = primary;
  options.source_id = runtime::stableId("fusion/" + vehicle_name);
  options.rig_source_id = runtime::stableId("fusion/" + vehicle_name + "/rig");
  options.seed_source_id = runtime::stableId("fusion/" + vehicle_name + "/seed");
  return options;
}

FusionCore::FusionCore(FusionOptions options, const std::vector<localization::SiteTarget>& site,
                       mapping::TargetMap map)
    : options_(std::move(options)),
      map_(options_.promotion),
      sync_(options_.sync),
      track_(trackOptionsOf(options_)),
      other_track_(trackOptionsOf(options_)),
      loop_(options_.loop_closure, !options_.air_vehicle, options_.source_id) {
  for (const auto& target : site) {
    if (target.surveyed_T_G_T) {
      map_.addSurveyed(target.info, *target.surveyed_T_G_T);
    } else {
      map_.addTarget(target.info);
    }
  }
  map_.adoptEstimates(map);
}

localization::CameraDecision FusionCore::onCameraInfo(const localization::CameraCalibration& calibration) {
  localization::CameraIntake intake = localization::checkCamera(calibration, options_.vehicle_id);
  if (intake.camera) cameras_[calibration.camera_id] = std::move(*intake.camera);
  return intake.decision;
}

InputDecision FusionCore::onFeatures(localization::FrameObservations features, std::int64_t now_ns) {
  if (features.vehicle_id != options_.vehicle_id) return InputDecision::kOtherVehicle;
  if (!cameras_.count(features.camera_id)) return InputDecision::kUnknownCamera;
  for (const auto& t : features.targets)
    if (!localization::isFinite(t)) return InputDecision::kNonFinite;
  const InputDecision decision = sync_.addFeatures(std::move(features), now_ns);
  if (decision == InputDecision::kRestarted) previous_pose_.reset();
  return decision;
}

InputDecision FusionCore::onHomography(localization::StampedHomography homography, std::int64_t now_ns) {
  if (homography.vehicle_id != options_.vehicle_id) return InputDecision::kOtherVehicle;
  if (!cameras_.count(homography.camera_id)) return InputDecision::kUnknownCamera;
  if (!map_.find(homography.homography.target_id)) return InputDecision::kUnknownTarget;
  const InputDecision decision = sync_.addHomography(std::move(homography), now_ns);
  if (decision == InputDecision::kRestarted) previous_pose_.reset();
  return decision;
}

InputDecision FusionCore::onMapTarget(std::uint64_t target_id, const mapping::ExternalEstimate& estimate) {
  if (estimate.source_id == options_.source_id) return InputDecision::kOwnEstimate;
  if (!map_.find(target_id)) return InputDecision::kTargetNotInSite;
  switch (map_.mergeExternal(target_id, estimate)) {
    case mapping::RecordResult::kStored:
      loop_.noteFleetRecord(map_, target_id, estimate.source_id);
      return InputDecision::kAccepted;
    case mapping::RecordResult::kNotNewer: return InputDecision::kNotNewer;
    case mapping::RecordResult::kInvalid: break;
  }
  return InputDecision::kInvalidRecord;
}

void FusionCore::recordPublished(std::uint64_t target_id, const mapping::ExternalEstimate& estimate) {
  map_.mergeExternal(target_id, estimate);
}

InputDecision FusionCore::onOdometry(std::uint64_t vehicle_id, const localization::OdometrySample& sample) {
  if (vehicle_id != options_.vehicle_id) return InputDecision::kOtherVehicle;
  if (!track_.addOdometry(sample)) return InputDecision::kStale;
  other_track_.addOdometry(sample);
  return InputDecision::kAccepted;
}

std::vector<InstantResult> FusionCore::poll(std::int64_t now_ns) {
  std::vector<std::uint64_t> cameras;
  for (const auto& [id, camera] : cameras_) {
    (void)camera;
    cameras.push_back(id);
  }
  std::vector<InstantResult> results;
  for (const PendingInstant& pending : sync_.takeReady(
           now_ns, cameras, [this](std::uint64_t target_id) { return map_.find(target_id) != nullptr; }))
    results.push_back(estimate(pending));
  return results;
}

std::vector<InstantResult> FusionCore::flush() {
  std::vector<InstantResult> results;
  for (const PendingInstant& pending : sync_.takeAll()) results.push_back(estimate(pending));
  if (auto closure = loop_.closeNow(map_)) {
    InstantResult result;
    result.stamp_ns = last_stamp_ns_;
    addLoopClosure(result, std::move(*closure));
    results.push_back(std::move(result));
  }
  return results;
}

void FusionCore::addLoopClosure(InstantResult& result, localization::LoopClosure closure) {
  result.counters.push_back(closure.rejected ? "loop.rejected" : "loop.closed");
  result.counters.push_back("loop." + closure.trigger);
  for (const std::uint64_t id : closure.changed_targets)
    if (std::find(result.changed_targets.begin(), result.changed_targets.end(), id) == result.changed_targets.end())
      result.changed_targets.push_back(id);
  result.loop_closure = std::move(closure);
}

std::optional<VehicleEstimate> FusionCore::estimateWith(Estimator estimator,
                                                        const std::vector<const Sighting*>& use,
                                                        const std::optional<Pose>& start,
                                                        InstantResult* result) const {
  if (estimator == Estimator::kSeed) {
    localization::SeedResult seed =
        localization::seedEstimate(use, !options_.air_vehicle, options_.reference_distance_m);
    if (result)
      for (const auto event : seed.events)
        result->counters.push_back(std::string("seed.") + localization::toString(event));
    return seed.estimate;
  }
  auto rig = localization::rigEstimate(use, start, {!options_.air_vehicle, options_.max_rms_px});
  if (!rig && result) result->counters.push_back(toString(InstantEvent::kRigFailed));
  return rig;
}

void FusionCore::coast(InstantResult& result) const {
  const auto coasted = track_.coast(result.stamp_ns);
  if (!coasted) return;
  VehicleEstimate estimate;
  estimate.T_G_V = coasted->T_G_V;
  estimate.covariance = coasted->covariance;
  estimate.coasted_ns = coasted->since_fix_ns;
  result.poses.push_back({options_.source_id, estimate});
  result.counters.push_back(toString(InstantEvent::kCoastedPose));
}

InstantResult FusionCore::estimate(const PendingInstant& pending) {
  InstantResult result = estimateMeasured(pending);
  if (!result.poses.empty()) {
    if (coasting_) {
      result.recovery = result.track;
      result.counters.push_back(toString(InstantEvent::kRecovered));
    }
    coasting_ = false;
    return result;
  }
  coast(result);
  coasting_ = coasting_ || !result.poses.empty();
  return result;
}

InstantResult FusionCore::estimateMeasured(const PendingInstant& pending) {
  InstantResult result;
  result.stamp_ns = pending.stamp_ns;
  last_stamp_ns_ = std::max(last_stamp_ns_, pending.stamp_ns);
  result.counters.push_back(toString(InstantEvent::kProcessedInstant));
  result.cameras = static_cast<int>(pending.features.size());
  result.homographies = static_cast<int>(pending.homographies.size());

  std::vector<Sighting> sightings;
  for (const auto& [camera_id, features] : pending.features) {
    const localization::RigCamera& camera = cameras_.at(camera_id);
    for (const auto& view : features.targets) {
      const mapping::MapEntry* entry = map_.find(view.target_id);
      if (!entry) {
        result.counters.push_back(toString(InstantEvent::kUnknownTarget));
        continue;
      }
      Sighting s;
      s.camera = &camera;
      s.view = view;
      // A covariance that is not positive definite would break the weights: floored.
      for (auto& covariance : s.view.covariances_px2)
        covariance = localization::usableCornerCovariance(covariance);
      s.corners_T = mapping::targetCorners(entry->info);
      const auto h = pending.homographies.find({camera_id, view.target_id});
      if (h != pending.homographies.end()) s.homography = &h->second.homography;
      s.localizer = map_.localizer(view.target_id);
      sightings.push_back(std::move(s));
    }
  }
  std::vector<const Sighting*> localizing;
  for (const Sighting& s : sightings)
    if (s.localizer) localizing.push_back(&s);
  if (localizing.empty()) {
    result.counters.push_back(toString(sightings.empty() ? InstantEvent::kSkippedNoTarget
                                                         : InstantEvent::kSkippedNoLocalizingTarget));
    return result;
  }

  result.seed = estimateWith(Estimator::kSeed, localizing, std::nullopt, &result);
  std::optional<Pose> start;
  if (previous_pose_ && pending.stamp_ns - previous_pose_->first <= options_.previous_pose_max_age_ns) {
    start = previous_pose_->second;
  } else if (result.seed) {
    start = result.seed->T_G_V;
  }
  result.rig = estimateWith(Estimator::kRig, localizing, start, &result);
  const auto drop_uncertain = [&](std::optional<VehicleEstimate>& estimate, InstantEvent event) {
    if (!estimate) return;
    const double sigma = std::sqrt(estimate->covariance.topLeftCorner<3, 3>().trace());
    if (sigma <= options_.max_position_sigma_m) return;
    estimate.reset();
    result.counters.push_back(toString(event));
  };
  drop_uncertain(result.seed, InstantEvent::kUncertainSeed);
  drop_uncertain(result.rig, InstantEvent::kUncertainRig);

  const bool rig_first = options_.primary == Estimator::kRig;
  // Two estimates of one instant that disagree in their own uncertainty cannot both be right: the
  // selected estimator's is kept (its track still checks it), the other's does not go out.
  if (result.rig && result.seed) {
    const double d2 = localization::disagreement({result.rig->T_G_V, result.rig->covariance},
                                                 {result.seed->T_G_V, result.seed->covariance}, !options_.air_vehicle);
    if (d2 > (options_.air_vehicle ? localization::kChi2Gate6Dof : localization::kChi2Gate3Dof)) {
      (rig_first ? result.seed : result.rig).reset();
      result.counters.push_back(toString(rig_first ? InstantEvent::kDisagreeingSeed : InstantEvent::kDisagreeingRig));
    }
  }
  const std::optional<VehicleEstimate>& selected = rig_first ? result.rig : result.seed;
  const std::optional<VehicleEstimate>& other = rig_first ? result.seed : result.rig;
  const VehicleEstimate* primary = nullptr;
  if (selected) {
    primary = &*selected;
    result.primary_from = options_.primary;
  } else if (other && !rig_first) {
    // Only the rig stands in (for the seed method without homographies): when the rig estimator fails
    // or is unsure, the instant's corners or targets are suspect and the seed method's pose from them
    // is too (a generated fleet: 153 mm off at σ 16 mm, where the rig's fit had failed).
    primary = &*other;
    result.primary_from = Estimator::kRig;
    result.counters.push_back(toString(InstantEvent::kPrimaryFromRig));
  }
  if (!primary) {
    result.counters.push_back(toString(InstantEvent::kSkippedNoEstimate));
    return result;
  }
  result.track = track_.update(pending.stamp_ns, primary->T_G_V, primary->covariance);
  result.counters.push_back(trackCounter(result.track->decision));
  if (!localization::isTaken(result.track->decision)) return result;
  result.poses.push_back({options_.source_id, *primary});
  if (other) {
    const auto check = other_track_.update(pending.stamp_ns, other->T_G_V, other->covariance);
    result.counters.push_back(trackCounter(check.decision, otherEstimator(options_.primary)));
    if (localization::isTaken(check.decision))
      result.poses.push_back({rig_first ? options_.seed_source_id : options_.rig_source_id, *other});
  }
  result.counters.push_back(toString(InstantEvent::kProcessedPose));
  previous_pose_ = std::make_pair(pending.stamp_ns, primary->T_G_V);

  const Estimator from = *result.primary_from;
  const Pose primary_T_G_V = primary->T_G_V;
  const localization::ChainResult chained =
      localization::chainTargets(map_, sightings, localizing, *primary,
                                 [&](const std::vector<const Sighting*>& subset) {
                                   return estimateWith(from, subset, primary_T_G_V, nullptr);
                                 },
                                 pending.stamp_ns,
                                 {from, localization::CaseIVMethod::kPlaneHomography,
                                  options_.max_target_rms_px, options_.reference_distance_m});
  result.changed_targets = chained.changed_targets;
  for (const auto outcome : chained.outcomes)
    result.counters.push_back(outcome == mapping::ObserveResult::kFused
                                  ? "processed.target_observations"
                                  : std::string("chain.") + mapping::toString(outcome));
  for (const auto event : chained.events)
    result.counters.push_back(std::string("chain.") + localization::toString(event));
  loop_.addInstant(map_, sightings, *primary, pending.stamp_ns);
  if (auto closure = loop_.closeIfDue(map_, pending.stamp_ns)) addLoopClosure(result, std::move(*closure));
  return result;
}

}  // namespace daisy::services::fusion
