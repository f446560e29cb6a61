#include "homography/homography_core.hpp"

#include <cmath>
#include <set>
#include <stdexcept>
#include <tuple>
#include <utility>

namespace daisy::services::homography {

using runtime::Disposition;

const char* toString(FrameDecision decision) {
  switch (decision) {
    case FrameDecision::kProcessed:
      return "frames";
    case FrameDecision::kRestarted:
      return "camera_stream";
    case FrameDecision::kOtherVehicle:
      return "other_vehicle";
    case FrameDecision::kUnknownCamera:
      return "unknown_camera";
    case FrameDecision::kDuplicateFrame:
      return "duplicate_frame";
    case FrameDecision::kOutOfOrderFrame:
      return "out_of_order_frame";
  }
  return "unknown";
}

Disposition dispositionOf(FrameDecision decision) {
  switch (decision) {
    case FrameDecision::kProcessed:
    case FrameDecision::kRestarted:
      return Disposition::kAccepted;
    case FrameDecision::kOtherVehicle:
      return Disposition::kIgnored;
    default:
      return Disposition::kDropped;
  }
}

const char* toString(TargetDecision decision) {
  return decision == TargetDecision::kUnknownTarget ? "unknown_target" : "duplicate_target";
}

Disposition dispositionOf(TargetDecision) { return Disposition::kDropped; }

const char* toString(MapRecordDecision decision) {
  switch (decision) {
    case MapRecordDecision::kAccepted:
      return "map_targets";
    case MapRecordDecision::kUnknownTarget:
      return "map_target_unknown";
    case MapRecordDecision::kNotNewer:
      return "map_target_not_newer";
  }
  return "unknown";
}

Disposition dispositionOf(MapRecordDecision decision) {
  switch (decision) {
    case MapRecordDecision::kAccepted:
      return Disposition::kAccepted;
    case MapRecordDecision::kNotNewer:
      return Disposition::kIgnored;
    case MapRecordDecision::kUnknownTarget:
      break;
  }
  return Disposition::kDropped;
}

std::vector<runtime::CountedEvent> countedEvents(const FrameResult& result) {
  if (!runtime::isAccepted(result.decision)) return {runtime::countedEvent(result.decision)};
  std::vector<runtime::CountedEvent> out;
  if (result.decision == FrameDecision::kRestarted)
    out.push_back({std::string("restarted.") + toString(FrameDecision::kRestarted)});
  out.push_back({std::string("processed.") + toString(FrameDecision::kProcessed)});
  for (const TargetDecision skipped : result.skipped) out.push_back(runtime::countedEvent(skipped));
  for (const auto& estimate : result.estimates)
    out.push_back({std::string("estimates.") + localization::toString(estimate.homography.choice)});
  return out;
}

HomographyCoreOptions coreOptionsFor(const scenario::Scenario& site, const std::string& vehicle_name,
                                     double reference_distance_m) {
  const auto vehicle = localization::siteVehicle(site, vehicle_name);
  if (!vehicle)
    throw std::invalid_argument("no vehicle '" + vehicle_name + "' in scenario '" + site.name + "'");
  HomographyCoreOptions options;
  options.vehicle_id = vehicle->vehicle_id;
  options.ground_vehicle = !vehicle->air;
  options.reference_distance_m = reference_distance_m;
  return options;
}

HomographyCore::HomographyCore(const HomographyCoreOptions& options,
                               std::vector<localization::SiteTarget> site)
    : options_(options) {
  if (!(options_.reference_distance_m > 0) || !std::isfinite(options_.reference_distance_m))
    throw std::invalid_argument("reference distance must be a finite number > 0");
  for (auto& target : site) {
    const std::uint64_t id = target.info.target_id;
    TargetState state;
    state.site = std::move(target);
    if (!targets_.emplace(id, std::move(state)).second)
      throw std::invalid_argument("two site targets share the id of '" + targets_.at(id).site.info.name +
                                  "'");
    chooseCalibration(targets_.at(id));
  }
}

localization::CameraDecision HomographyCore::setCamera(const localization::CameraCalibration& calibration) {
  localization::CameraIntake intake = localization::checkCamera(calibration, options_.vehicle_id);
  if (intake.camera) cameras_[calibration.camera_id] = std::move(*intake.camera);
  return intake.decision;
}

MapRecordDecision HomographyCore::setTarget(std::uint64_t target_id,
                                            const mapping::ExternalEstimate& estimate) {
  const auto it = targets_.find(target_id);
  if (it == targets_.end()) return MapRecordDecision::kUnknownTarget;
  TargetState& target = it->second;
  const auto previous = target.sources.find(estimate.source_id);
  // A source's newest revision counts; a restarted source (revisions from 0 again) has newer stamps.
  if (previous != target.sources.end() && estimate.revision <= previous->second.revision &&
      estimate.stamp_ns <= previous->second.stamp_ns)
    return MapRecordDecision::kNotNewer;
  target.sources[estimate.source_id] = estimate;
  chooseCalibration(target);
  return MapRecordDecision::kAccepted;
}

void HomographyCore::chooseCalibration(TargetState& target) {
  // Rank: surveyed before calibrated, then the newest stamp, then the highest revision.
  const mapping::ExternalEstimate* best = nullptr;
  auto rank = [](const mapping::ExternalEstimate& s) {
    return std::make_tuple(s.status == mapping::TargetStatus::kSurveyed, s.stamp_ns, s.revision);
  };
  for (const auto& [source_id, estimate] : target.sources) {
    (void)source_id;
    if (estimate.status != mapping::TargetStatus::kSurveyed &&
        estimate.status != mapping::TargetStatus::kCalibrated)
      continue;
    if (best == nullptr || rank(estimate) > rank(*best)) best = &estimate;
  }
  if (best != nullptr && (best->status == mapping::TargetStatus::kSurveyed || !target.site.surveyed_T_G_T)) {
    target.T_G_T = best->T_G_T;
  } else {
    target.T_G_T = target.site.surveyed_T_G_T;
  }
}

std::optional<Pose> HomographyCore::calibratedPose(std::uint64_t target_id) const {
  const auto it = targets_.find(target_id);
  if (it == targets_.end()) return std::nullopt;
  return it->second.T_G_T;
}

FrameDecision HomographyCore::admitFrame(const localization::FrameObservations& frame, std::int64_t now_ns) {
  if (frame.vehicle_id != options_.vehicle_id) return FrameDecision::kOtherVehicle;
  if (!cameras_.count(frame.camera_id)) return FrameDecision::kUnknownCamera;
  FrameDecision decision = FrameDecision::kProcessed;
  const auto stream = streams_.find(frame.camera_id);
  if (stream != streams_.end() && frame.stamp_ns <= stream->second.last_stamp_ns) {
    Stream& s = stream->second;
    if (frame.stamp_ns == s.last_stamp_ns) return FrameDecision::kDuplicateFrame;
    if (now_ns != 0 && s.first_rejected_now_ns == 0) s.first_rejected_now_ns = now_ns;
    const bool live = now_ns != 0 && std::abs(now_ns - frame.stamp_ns) <= options_.restart_window_ns;
    const bool stalled = now_ns != 0 && now_ns - s.first_rejected_now_ns >= options_.restart_after_ns;
    const bool far_back = s.last_stamp_ns - frame.stamp_ns >= options_.restart_back_ns;
    if (!far_back || (!live && !stalled)) return FrameDecision::kOutOfOrderFrame;
    decision = FrameDecision::kRestarted;
  }
  streams_[frame.camera_id] = Stream{frame.stamp_ns, 0};
  return decision;
}

FrameResult HomographyCore::processFrame(const localization::FrameObservations& frame, std::int64_t now_ns) {
  FrameResult result;
  result.decision = admitFrame(frame, now_ns);
  if (!runtime::isAccepted(result.decision)) return result;
  const localization::RigCamera& camera = cameras_.at(frame.camera_id);
  std::set<std::uint64_t> seen;
  result.estimates.reserve(frame.targets.size());
  for (const auto& view : frame.targets) {
    const auto target = targets_.find(view.target_id);
    if (target == targets_.end()) {
      result.skipped.push_back(TargetDecision::kUnknownTarget);
      continue;
    }
    if (!seen.insert(view.target_id).second) {
      result.skipped.push_back(TargetDecision::kDuplicateTarget);
      continue;
    }
    localization::StampedHomography stamped;
    stamped.camera_id = frame.camera_id;
    stamped.vehicle_id = frame.vehicle_id;
    stamped.stamp_ns = frame.stamp_ns;
    stamped.sequence_number = frame.sequence_number;
    stamped.homography = localization::estimateTargetHomography(
        view, camera, target->second.site.corners_T, target->second.T_G_T, options_.reference_distance_m,
        options_.ground_vehicle);
    if (stamped.homography.G) stamped.reference_camera_id = frame.camera_id;
    result.estimates.push_back(std::move(stamped));
  }
  return result;
}

}  // namespace daisy::services::homography
