#include "report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iomanip>
#include <set>
#include <sstream>

#include "localization/site.hpp"
#include "mapping/fused_map.hpp"
#include "metrics.hpp"
#include "runtime/ids.hpp"
#include "runtime/pose_message.hpp"
#include "geometry/uav_regulation.hpp"
#include "scenario/truth.hpp"

namespace daisy::tools {
namespace {

using nlohmann::json;

constexpr double kRadToDeg = 180.0 / M_PI;
constexpr double kChainedWithinM = 0.03;
constexpr std::uint64_t kSeenOften = 5;

Eigen::Vector3d positionOf(const msg::Pose& pose) {
  return {pose.position_m[0], pose.position_m[1], pose.position_m[2]};
}

Eigen::Quaterniond rotationOf(const msg::Pose& pose) {
  return Eigen::Quaterniond(pose.quaternion_wxyz[0], pose.quaternion_wxyz[1], pose.quaternion_wxyz[2],
                            pose.quaternion_wxyz[3]);
}

json vec3(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }
json quatWxyz(const Eigen::Quaterniond& q) { return json::array({q.w(), q.x(), q.y(), q.z()}); }

json optionalNumber(const std::optional<double>& value) { return value ? json(*value) : json(nullptr); }

bool isChained(msg::TargetStatus status) {
  return status == msg::TargetStatus::kChained || status == msg::TargetStatus::kCalibrated;
}

std::string fixed(const json& value, double scale, int digits, const char* unit) {
  if (!value.is_number()) return "-";
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f %s", digits, value.get<double>() * scale, unit);
  return buffer;
}

}  // namespace

VehicleTruthFn scenarioTruth(const scenario::Scenario& scenario) {
  return [&scenario](const std::string& vehicle, double t_s) -> std::optional<geometry::Pose> {
    for (const scenario::Vehicle& v : scenario.vehicles)
      if (v.id == vehicle) return scenario::vehiclePoseAt(v, t_s);
    return std::nullopt;
  };
}

const char* targetStatusName(msg::TargetStatus status) {
  switch (status) {
    case msg::TargetStatus::kSurveyed: return "surveyed";
    case msg::TargetStatus::kChained: return "chained";
    case msg::TargetStatus::kCalibrated: return "calibrated";
    case msg::TargetStatus::kRetired: return "retired";
    case msg::TargetStatus::kUnknown: break;
  }
  return "unknown";
}

RunRecorder::RunRecorder(const scenario::Scenario& scenario, RunInfo info) : scenario_(scenario), info_(std::move(info)) {
  const std::string other = info_.estimator == "rig" ? "seed" : "rig";
  for (const scenario::Vehicle& vehicle : scenario_.vehicles) {
    vehicle_names_[runtime::stableId(vehicle.id)] = vehicle.id;
    // Fusion's convention: the primary estimator as fusion/<vehicle>, each estimator also (or only the
    // other one) as fusion/<vehicle>/<rig|seed>.
    sources_[runtime::stableId("fusion/" + vehicle.id)] = {vehicle.id, info_.estimator, true};
    sources_[runtime::stableId("fusion/" + vehicle.id + "/" + info_.estimator)] = {vehicle.id, info_.estimator, false};
    sources_[runtime::stableId("fusion/" + vehicle.id + "/" + other)] = {vehicle.id, other, false};
  }
  for (const scenario::Target& target : scenario_.targets) targets_by_key_[localization::targetId(target)] = &target;
}

std::optional<RunRecorder::Source> RunRecorder::sourceOf(std::uint64_t source_id) const {
  const auto it = sources_.find(source_id);
  if (it == sources_.end()) return std::nullopt;
  return it->second;
}

std::string RunRecorder::vehicleName(std::uint64_t vehicle_id) const {
  const auto it = vehicle_names_.find(vehicle_id);
  return it == vehicle_names_.end() ? std::to_string(vehicle_id) : it->second;
}

const scenario::Target* RunRecorder::targetOf(std::uint64_t target_id, const std::string& name) const {
  const auto it = targets_by_key_.find(target_id);
  if (it != targets_by_key_.end()) return it->second;
  for (const scenario::Target& target : scenario_.targets)
    if (target.id == name) return &target;
  return nullptr;
}

void RunRecorder::addPose(const msg::VehiclePose& pose, std::int64_t receive_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  poses_.push_back({pose, receive_ns});
}

void RunRecorder::addTarget(const msg::TargetEstimate& estimate) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto& kept = targets_[{estimate.target_id, estimate.source_id}];
  if (kept.target_id == 0 || estimate.revision >= kept.revision) kept = estimate;
}

void RunRecorder::addFeatures(const msg::FrameFeatures& features) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const msg::TargetObservation& seen : features.targets) ++sightings_[{features.vehicle_id, seen.target_id}];
}

void RunRecorder::addHeartbeat(const msg::Heartbeat& heartbeat) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto& kept = heartbeats_[{heartbeat.service_id, heartbeat.instance_id}];
  if (kept.service_id == 0 || heartbeat.sequence_number >= kept.sequence_number) kept = heartbeat;
}

void RunRecorder::addUavError(const msg::UavError& error, std::int64_t receive_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  uav_.push_back({error, receive_ns});
}

void RunRecorder::addCommand(const msg::VelocityCommand& command, std::int64_t receive_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  commands_.push_back({command, receive_ns});
}

void RunRecorder::addTruth(const msg::SimTruth& truth) {
  if (truth.kind != msg::EntityKind::kVehicle && truth.kind != msg::EntityKind::kUav) return;
  const geometry::Pose T = runtime::toPose(truth.T_G_E);
  std::lock_guard<std::mutex> lock(truth_mutex_);
  truth_[truth.name][truth.stamp_ns] = T;
}

std::optional<geometry::Pose> RunRecorder::recordedTruth(const std::string& vehicle, double t_s) const {
  const auto stamp = info_.epoch_ns + static_cast<std::int64_t>(std::llround(t_s * 1e9));
  std::lock_guard<std::mutex> lock(truth_mutex_);
  const auto it = truth_.find(vehicle);
  if (it == truth_.end() || it->second.empty()) return std::nullopt;
  auto at = it->second.lower_bound(stamp - 1'000'000);
  if (at == it->second.end() || at->first > stamp + 1'000'000) return std::nullopt;
  return at->second;
}

void RunRecorder::setServices(std::vector<ServiceRecord> services) {
  std::lock_guard<std::mutex> lock(mutex_);
  services_ = std::move(services);
}

void RunRecorder::setInfo(const RunInfo& info) {
  std::lock_guard<std::mutex> lock(mutex_);
  info_ = info;
}

std::size_t RunRecorder::poseCount() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return poses_.size();
}

std::vector<std::uint32_t> RunRecorder::heartbeatPids() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::uint32_t> pids;
  for (const auto& [key, beat] : heartbeats_) pids.push_back(beat.pid);
  return pids;
}

double RunRecorder::scenarioTime(std::int64_t stamp_ns) const {
  return static_cast<double>(stamp_ns - info_.epoch_ns) * 1e-9;
}

std::int64_t RunRecorder::frameWallNs(std::int64_t stamp_ns) const {
  const double rate = info_.rate > 0 ? info_.rate : 1.0;
  return info_.epoch_ns + static_cast<std::int64_t>(std::llround(static_cast<double>(stamp_ns - info_.epoch_ns) / rate));
}

std::vector<VehicleFigures> RunRecorder::vehicleFigures(const VehicleTruthFn& truth) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<VehicleFigures> out;
  for (const scenario::Vehicle& vehicle : scenario_.vehicles) {
    VehicleFigures figures;
    figures.vehicle = vehicle.id;
    figures.primary = info_.estimator;
    for (const std::string method : {"rig", "seed"}) {
      std::vector<double> position_errors, yaw_errors, rotation_errors, latencies, coasted_errors;
      for (const PoseRecord& record : poses_) {
        const auto source = sourceOf(record.pose.source_id);
        if (!source || vehicleName(record.pose.vehicle_id) != vehicle.id || source->method != method) continue;
        // The primary's figures come from the primary source; a copy under fusion/<v>/<primary> is ignored.
        if (method == info_.estimator && !source->primary) continue;
        if (record.pose.status == msg::PoseStatus::kCoasted) {
          if (const auto T_G_V_true = truth(vehicle.id, scenarioTime(record.pose.stamp_ns)))
            coasted_errors.push_back((positionOf(record.pose.T_G_V) - T_G_V_true->translation()).norm());
          continue;
        }
        latencies.push_back(static_cast<double>(record.receive_ns - frameWallNs(record.pose.stamp_ns)) * 1e-6);
        const auto T_G_V_true = truth(vehicle.id, scenarioTime(record.pose.stamp_ns));
        if (!T_G_V_true) continue;
        const Eigen::Quaterniond q_true(T_G_V_true->linear());
        const Eigen::Quaterniond q = rotationOf(record.pose.T_G_V);
        position_errors.push_back((positionOf(record.pose.T_G_V) - T_G_V_true->translation()).norm());
        yaw_errors.push_back(std::abs(wrapAngle(yawOf(q) - yawOf(q_true))) * kRadToDeg);
        rotation_errors.push_back(rotationAngleBetween(q, q_true) * kRadToDeg);
      }
      if (latencies.empty() && coasted_errors.empty()) continue;
      EstimatorFigures& e = figures.estimators[method];
      e.coasted = coasted_errors.size();
      e.coasted_position_max_m = maxOf(coasted_errors);
      e.poses = latencies.size();
      e.position_rmse_m = rms(position_errors);
      e.position_max_m = maxOf(position_errors);
      e.yaw_rmse_deg = rms(yaw_errors);
      e.yaw_max_deg = maxOf(yaw_errors);
      e.rotation_rmse_deg = rms(rotation_errors);
      e.latency_p50_ms = percentile(latencies, 50);
      e.latency_p99_ms = percentile(latencies, 99);
    }
    const std::uint64_t vehicle_id = runtime::stableId(vehicle.id);
    const std::uint64_t map_source = runtime::stableId("fusion/" + vehicle.id);
    TargetFigures& t = figures.targets;
    std::vector<double> errors;
    for (const scenario::Target& target : scenario_.targets) {
      if (target.surveyed || target.mounted()) continue;  // a target riding on a drone is no map target
      const std::uint64_t key = localization::targetId(target);
      const auto seen_it = sightings_.find({vehicle_id, key});
      const std::uint64_t seen = seen_it == sightings_.end() ? 0 : seen_it->second;
      const auto estimate_it = targets_.find({key, map_source});
      const bool chained = estimate_it != targets_.end() && isChained(estimate_it->second.status);
      if (seen > 0) ++t.unknown_seen;
      if (chained) {
        ++t.chained;
        if (estimate_it->second.status == msg::TargetStatus::kCalibrated) ++t.calibrated;
        errors.push_back((positionOf(estimate_it->second.T_G_T) - target.T_G_T.translation()).norm());
      }
      if (seen >= kSeenOften) {
        ++t.unknown_seen_5;
        if (chained) {
          ++t.chained_of_seen_5;
          if (errors.back() <= kChainedWithinM) ++t.within_3cm_of_seen_5;
        } else {
          t.missing.push_back(target.id);
        }
      }
    }
    t.position_rmse_m = rms(errors);
    t.position_max_m = maxOf(errors);
    out.push_back(std::move(figures));
  }
  return out;
}

nlohmann::json RunRecorder::uavSummary(const VehicleTruthFn& truth) const {
  constexpr double kConverged = 1e-2;  // the goal: ||e_v|| and ||e_w|| below 1e-2
  json drones = json::array();
  for (const scenario::Vehicle& vehicle : scenario_.vehicles) {
    if (!vehicle.desired_pose) continue;
    const std::uint64_t id = runtime::stableId(vehicle.id);
    std::vector<const msg::UavError*> errors;
    std::size_t lost = 0, ambiguous = 0;
    for (const UavRecord& r : uav_) {
      if (r.error.uav_id != id) continue;
      if (r.error.status == msg::UavStatus::kLost) ++lost;
      if (r.error.status == msg::UavStatus::kAmbiguous) ++ambiguous;
      if (r.error.status == msg::UavStatus::kTracked) errors.push_back(&r.error);
    }
    std::sort(errors.begin(), errors.end(), [](auto a, auto b) { return a->stamp_ns < b->stamp_ns; });
    json d = {{"uav", vehicle.id}, {"tracked", errors.size()}, {"lost", lost}, {"ambiguous", ambiguous}};
    const auto norm = [](const std::array<double, 3>& v) { return Eigen::Vector3d(v.data()).norm(); };
    std::optional<double> converged_t;
    for (auto it = errors.rbegin(); it != errors.rend(); ++it) {
      if (norm((*it)->e_v) >= kConverged || norm((*it)->e_omega) >= kConverged) break;
      converged_t = scenarioTime((*it)->stamp_ns);
    }
    d["converged_t"] = optionalNumber(converged_t);
    // The last error whose truth is known (the simulator's last truths may not have arrived).
    while (!errors.empty() && !truth(vehicle.id, scenarioTime(errors.back()->stamp_ns))) errors.pop_back();
    if (!errors.empty()) {
      const msg::UavError& first = *errors.front();
      const msg::UavError& last = *errors.back();
      d["first_e_v_norm"] = norm(first.e_v);
      d["first_e_w_norm"] = norm(first.e_omega);
      d["final_t"] = scenarioTime(last.stamp_ns);
      d["final_e_v_norm"] = norm(last.e_v);
      d["final_e_w_norm"] = norm(last.e_omega);
      for (const auto& [key, e] : {std::pair{"start", &first}, std::pair{"final", &last}}) {
        if (const auto T = truth(vehicle.id, scenarioTime(e->stamp_ns))) {
          d[std::string(key) + "_position_error_m"] = (T->translation() - vehicle.desired_pose->translation()).norm();
          d[std::string(key) + "_attitude_error_deg"] =
              rotationAngleBetween(Eigen::Quaterniond(T->linear()), Eigen::Quaterniond(vehicle.desired_pose->linear())) *
              kRadToDeg;
        }
      }
    }
    std::vector<double> position_errors;
    for (const PoseRecord& r : poses_) {
      if (r.pose.vehicle_id != id) continue;
      if (const auto T = truth(vehicle.id, scenarioTime(r.pose.stamp_ns)))
        position_errors.push_back((positionOf(r.pose.T_G_V) - T->translation()).norm());
    }
    d["pose_estimates"] = position_errors.size();
    d["position_rmse_m"] = optionalNumber(rms(position_errors));
    drones.push_back(std::move(d));
  }
  std::vector<double> latencies;
  std::size_t holds = 0;
  for (const CommandRecord& r : commands_) {
    if (r.command.mode == msg::CommandMode::kHold) {
      ++holds;
      continue;
    }
    latencies.push_back(static_cast<double>(r.receive_ns - frameWallNs(r.command.stamp_ns)) * 1e-6);
  }
  return {{"drones", drones},
          {"commands", commands_.size()},
          {"holds", holds},
          {"command_latency_ms",
           {{"p50", optionalNumber(percentile(latencies, 50))}, {"p99", optionalNumber(percentile(latencies, 99))},
            {"count", latencies.size()}}}};
}

nlohmann::json RunRecorder::buildReport(const VehicleTruthFn& truth) const {
  const std::vector<VehicleFigures> figures = vehicleFigures(truth);
  std::lock_guard<std::mutex> lock(mutex_);
  json report;
  report["scenario"] = info_.scenario_name;
  report["dds"] = info_.dds;

  json poses = json::array();
  std::vector<double> latencies;
  double last_t = 0;
  for (const PoseRecord& record : poses_) {
    const auto source = sourceOf(record.pose.source_id);
    if (!source || !source->primary) continue;
    const double t = scenarioTime(record.pose.stamp_ns);
    last_t = std::max(last_t, t);
    const double latency_ms = static_cast<double>(record.receive_ns - frameWallNs(record.pose.stamp_ns)) * 1e-6;
    latencies.push_back(latency_ms);
    // A mothership publishes the poses of the drones it sees under its own source.
    const std::string vehicle = vehicleName(record.pose.vehicle_id);
    json entry = {{"t", t},
                  {"vehicle", vehicle},
                  {"position", vec3(positionOf(record.pose.T_G_V))},
                  {"quaternion_wxyz", quatWxyz(rotationOf(record.pose.T_G_V))},
                  {"method", vehicle == source->vehicle ? source->method : "uav"},
                  {"latency_ms", latency_ms}};
    std::set<int> cases;
    for (const msg::PoseSource& s : record.pose.sources) cases.insert(s.paper_case);
    entry["cases"] = cases;
    if (record.pose.status == msg::PoseStatus::kCoasted) entry["coasted_s"] = record.pose.coasted_s;
    if (const auto T_true = truth(vehicle, t)) {
      entry["true_position"] = vec3(T_true->translation());
      entry["true_quaternion_wxyz"] = quatWxyz(Eigen::Quaterniond(T_true->linear()));
      entry["error_m"] = (positionOf(record.pose.T_G_V) - T_true->translation()).norm();
    }
    poses.push_back(std::move(entry));
  }
  report["poses"] = std::move(poses);

  json targets = json::array();
  for (const auto& [key, estimate] : targets_) {
    const scenario::Target* target = targetOf(estimate.target_id, estimate.target_name);
    const auto source = sourceOf(estimate.source_id);
    json entry = {{"id", target ? target->id : estimate.target_name},
                  {"key", estimate.target_id},
                  {"source", source ? source->vehicle : std::to_string(estimate.source_id)},
                  {"position", vec3(positionOf(estimate.T_G_T))},
                  {"quaternion_wxyz", quatWxyz(rotationOf(estimate.T_G_T))},
                  {"status", targetStatusName(estimate.status)},
                  {"observations", estimate.observation_count},
                  {"revision", estimate.revision}};
    if (source) {
      const auto seen = sightings_.find({runtime::stableId(source->vehicle), estimate.target_id});
      entry["sightings"] = seen == sightings_.end() ? 0 : seen->second;
    }
    if (target) {
      entry["true_position"] = vec3(target->T_G_T.translation());
      entry["error_m"] = (positionOf(estimate.T_G_T) - target->T_G_T.translation()).norm();
      entry["rotation_error_deg"] =
          rotationAngleBetween(rotationOf(estimate.T_G_T), Eigen::Quaterniond(target->T_G_T.linear())) * kRadToDeg;
    }
    targets.push_back(std::move(entry));
  }
  report["targets"] = std::move(targets);

  // The true errors of the UAV paper's definitions, from the simulator's truth (frames as the fusion
  // service takes them: the paper's, z into the target).
  const scenario::Target* reference = nullptr;
  for (const scenario::Target& target : scenario_.targets)
    if (target.surveyed && !target.mounted() && reference == nullptr) reference = &target;
  geometry::Pose flip = geometry::Pose::Identity();
  flip.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  auto trueErrors = [&](const std::string& uav, double t) -> std::optional<geometry::uav::TrueRegulationError> {
    if (!scenario_.reference_camera_pose || reference == nullptr) return std::nullopt;
    const scenario::Vehicle* vehicle = nullptr;
    for (const scenario::Vehicle& v : scenario_.vehicles)
      if (v.id == uav) vehicle = &v;
    const scenario::Target* carried = nullptr;
    for (const scenario::Target& target : scenario_.targets)
      if (target.mounted_on == uav) carried = &target;
    const auto T_G_V = truth(uav, t);
    if (vehicle == nullptr || carried == nullptr || !vehicle->desired_pose || !T_G_V) return std::nullopt;
    const geometry::Pose T_IR_G = scenario_.reference_camera_pose->inverse();
    const Eigen::Vector3d c = scenario::targetCornersInTarget(*carried)[0];
    const Eigen::Vector3d c_ref = scenario::targetCornersInTarget(*reference)[0];
    return geometry::uav::regulationErrorFromGeometry(
        T_IR_G * *T_G_V * carried->T_V_T * flip, T_IR_G * *vehicle->desired_pose * carried->T_V_T * flip,
        T_IR_G * reference->T_G_T * flip, Eigen::Vector3d(c.x(), -c.y(), -c.z()), Eigen::Vector3d(c_ref.x(), -c_ref.y(), -c_ref.z()));
  };
  json uav = json::array();
  for (const UavRecord& record : uav_) {
    const std::string name = vehicleName(record.error.uav_id);
    const double t = scenarioTime(record.error.stamp_ns);
    static const char* const kStatus[] = {"tracked", "lost", "ambiguous"};
    json entry = {{"t", t},
                  {"uav", name},
                  {"status", kStatus[static_cast<std::size_t>(record.error.status) % 3]},
                  {"e_v", record.error.e_v},
                  {"e_w", record.error.e_omega},
                  {"covariance", record.error.covariance}};
    if (const auto true_errors = trueErrors(name, t)) {
      entry["true_e_v"] = vec3(true_errors->e_v);
      entry["true_e_w"] = vec3(true_errors->e_w);
    }
    for (auto it = poses_.rbegin(); it != poses_.rend(); ++it) {
      const auto source = sourceOf(it->pose.source_id);
      if (it->pose.vehicle_id == record.error.uav_id && it->pose.stamp_ns == record.error.stamp_ns && source &&
          source->primary) {
        entry["position"] = vec3(positionOf(it->pose.T_G_V));
        entry["quaternion_wxyz"] = quatWxyz(rotationOf(it->pose.T_G_V));
        break;
      }
    }
    if (const auto T_true = truth(name, t)) entry["true_position"] = vec3(T_true->translation());
    uav.push_back(std::move(entry));
  }
  report["uav"] = std::move(uav);
  if (!uav_.empty()) report["uav_summary"] = uavSummary(truth);
  report["latency_ms"] = {{"p50", optionalNumber(percentile(latencies, 50))},
                          {"p99", optionalNumber(percentile(latencies, 99))},
                          {"max", optionalNumber(maxOf(latencies))},
                          {"count", latencies.size()}};

  json summary;
  summary["estimator"] = info_.estimator;
  summary["domain"] = info_.domain;
  summary["rate"] = info_.rate;
  summary["epoch_ns"] = info_.epoch_ns;
  summary["last_pose_t"] = last_t;
  json vehicles = json::array();
  for (const VehicleFigures& v : figures) {
    json estimators = json::object();
    for (const auto& [method, e] : v.estimators) {
      estimators[method] = {{"poses", e.poses},
                            {"position_rmse_m", optionalNumber(e.position_rmse_m)},
                            {"position_max_m", optionalNumber(e.position_max_m)},
                            {"yaw_rmse_deg", optionalNumber(e.yaw_rmse_deg)},
                            {"yaw_max_deg", optionalNumber(e.yaw_max_deg)},
                            {"rotation_rmse_deg", optionalNumber(e.rotation_rmse_deg)},
                            {"latency_p50_ms", optionalNumber(e.latency_p50_ms)},
                            {"latency_p99_ms", optionalNumber(e.latency_p99_ms)},
                            {"coasted", e.coasted},
                            {"coasted_position_max_m", optionalNumber(e.coasted_position_max_m)}};
    }
    const TargetFigures& t = v.targets;
    vehicles.push_back({{"vehicle", v.vehicle},
                        {"primary", v.primary},
                        {"estimators", estimators},
                        {"targets",
                         {{"unknown_seen", t.unknown_seen},
                          {"unknown_seen_5", t.unknown_seen_5},
                          {"chained", t.chained},
                          {"calibrated", t.calibrated},
                          {"chained_of_seen_5", t.chained_of_seen_5},
                          {"within_3cm_of_seen_5", t.within_3cm_of_seen_5},
                          {"position_rmse_m", optionalNumber(t.position_rmse_m)},
                          {"position_max_m", optionalNumber(t.position_max_m)},
                          {"missing", t.missing}}}});
  }
  summary["vehicles"] = std::move(vehicles);

  // Services: as supervised, with the counters of their newest heartbeat (matched by pid).
  json services = json::array();
  json died = json::array();
  // A heartbeat is a supervised process's when its pid and name match; the others (another tool's
  // services, containers, where every service is pid 1) are told apart by their service id.
  auto countersOf = [&](const std::function<bool(const msg::Heartbeat&)>& of, std::string* state) {
    json counters = json::object(), dropped = json::object();
    const msg::Heartbeat* newest = nullptr;
    for (const auto& [key, beat] : heartbeats_)
      if (of(beat) && (!newest || beat.stamp_ns > newest->stamp_ns)) newest = &beat;
    if (newest) {
      for (const msg::Counter& c : newest->counters) {
        counters[c.name] = c.value;
        if (c.name.rfind("dropped.", 0) == 0 && c.value > 0) dropped[c.name.substr(8)] = c.value;
      }
      static const char* kStates[] = {"starting", "running", "degraded", "stopping"};
      const auto s = static_cast<std::size_t>(newest->state);
      *state = s < 4 ? kStates[s] : "unknown";
    }
    return std::make_pair(counters, dropped);
  };
  const auto beatOf = [](const ServiceRecord& s, const msg::Heartbeat& beat) {
    return static_cast<std::uint32_t>(s.pid) == beat.pid && s.name == beat.service_name;
  };
  const auto supervised = [&](const msg::Heartbeat& beat) {
    return std::any_of(services_.begin(), services_.end(), [&](const ServiceRecord& s) { return beatOf(s, beat); });
  };
  for (const ServiceRecord& s : services_) {
    std::string state = "no heartbeat";
    auto [counters, dropped] = countersOf([&](const msg::Heartbeat& beat) { return beatOf(s, beat); }, &state);
    services.push_back({{"name", s.name},
                        {"pid", s.pid},
                        {"ended", s.ended},
                        {"died", s.died},
                        {"restarts", s.restarts},
                        {"last_state", state},
                        {"dropped", dropped},
                        {"counters", counters}});
    if (s.died) died.push_back(s.name);
  }
  // Heartbeats of processes daisy did not start (another tool on the domain, a restarted service, containers).
  std::set<std::uint64_t> listed;
  for (const auto& [key, beat] : heartbeats_) {
    if (supervised(beat) || !listed.insert(beat.service_id).second) continue;
    std::string state;
    const std::uint64_t service_id = beat.service_id;
    auto [counters, dropped] = countersOf(
        [&](const msg::Heartbeat& other) { return other.service_id == service_id && !supervised(other); }, &state);
    services.push_back({{"name", beat.service_name},
                        {"pid", beat.pid},
                        {"host", beat.host},
                        {"ended", "not supervised"},
                        {"died", false},
                        {"last_state", state},
                        {"dropped", dropped},
                        {"counters", counters}});
  }
  summary["services"] = std::move(services);
  summary["services_died"] = std::move(died);
  report["summary"] = std::move(summary);
  return report;
}

std::string summaryText(const json& report) {
  std::ostringstream out;
  const json& summary = report.at("summary");
  out << report.value("tool", "daisy demo") << ": scenario " << report.value("scenario", "?") << " on " << report.value("dds", "?")
      << " (domain " << summary.value("domain", 0) << "), primary estimator " << summary.value("estimator", "?")
      << ", poses up to t = " << fixed(summary.value("last_pose_t", json()), 1.0, 1, "s") << "\n";
  for (const json& v : summary.at("vehicles")) {
    out << "vehicle " << v.value("vehicle", "?") << ":\n";
    char line[256];
    std::snprintf(line, sizeof(line), "  %-10s %6s %14s %10s %14s %10s %12s %12s %8s %10s\n", "estimator", "poses",
                  "position RMSE", "max", "yaw RMSE", "max", "latency p50", "p99", "coasted", "max");
    out << line;
    if (v.at("estimators").empty()) out << "  (no poses)\n";
    for (const auto& [method, e] : v.at("estimators").items()) {
      const std::string name = method + (method == v.value("primary", "") ? " *" : "");
      std::snprintf(line, sizeof(line), "  %-10s %6zu %14s %10s %14s %10s %12s %12s %8zu %10s\n", name.c_str(),
                    e.value("poses", std::size_t{0}), fixed(e["position_rmse_m"], 100, 2, "cm").c_str(),
                    fixed(e["position_max_m"], 100, 2, "cm").c_str(), fixed(e["yaw_rmse_deg"], 1, 3, "deg").c_str(),
                    fixed(e["yaw_max_deg"], 1, 3, "deg").c_str(), fixed(e["latency_p50_ms"], 1, 1, "ms").c_str(),
                    fixed(e["latency_p99_ms"], 1, 1, "ms").c_str(), e.value("coasted", std::size_t{0}),
                    fixed(e["coasted_position_max_m"], 100, 2, "cm").c_str());
      out << line;
    }
    const json& t = v.at("targets");
    out << "  targets: " << t.value("unknown_seen", 0) << " unknown seen (" << t.value("unknown_seen_5", 0)
        << " at least 5 times), " << t.value("chained", 0) << " chained (" << t.value("calibrated", 0)
        << " calibrated); of those seen 5+ times " << t.value("chained_of_seen_5", 0) << " chained, "
        << t.value("within_3cm_of_seen_5", 0) << " within 3 cm; error RMSE "
        << fixed(t["position_rmse_m"], 100, 2, "cm") << ", max " << fixed(t["position_max_m"], 100, 2, "cm") << "\n";
    if (!t.at("missing").empty()) {
      out << "  not chained although seen 5+ times:";
      for (const json& name : t.at("missing")) out << " " << name.get<std::string>();
      out << "\n";
    }
  }
  if (report.contains("uav_summary")) {
    const json& u = report.at("uav_summary");
    char line[320];
    std::snprintf(line, sizeof(line), "  %-8s %8s %6s %6s %12s %12s %12s %14s %12s %12s\n", "drone", "tracked", "lost",
                  "ambig", "converged", "final |e_v|", "final |e_w|", "to desired", "attitude", "pose RMSE");
    out << "drones (errors against their desired poses):\n" << line;
    for (const json& d : u.at("drones")) {
      std::snprintf(line, sizeof(line), "  %-8s %8zu %6zu %6zu %12s %12.2e %12.2e %14s %12s %12s\n",
                    d.value("uav", "?").c_str(), d.value("tracked", std::size_t{0}), d.value("lost", std::size_t{0}),
                    d.value("ambiguous", std::size_t{0}), fixed(d["converged_t"], 1, 1, "s").c_str(),
                    d.value("final_e_v_norm", 0.0), d.value("final_e_w_norm", 0.0),
                    fixed(d["final_position_error_m"], 100, 2, "cm").c_str(),
                    fixed(d["final_attitude_error_deg"], 1, 2, "deg").c_str(),
                    fixed(d["position_rmse_m"], 100, 2, "cm").c_str());
      out << line;
    }
    const json& l = u.at("command_latency_ms");
    out << "latency image stamp -> velocity command received: p50 " << fixed(l["p50"], 1, 1, "ms") << ", p99 "
        << fixed(l["p99"], 1, 1, "ms") << " (" << l.value("count", 0) << " steering commands, "
        << u.value("holds", 0) << " holds)\n";
  }
  const json& latency = report.at("latency_ms");
  out << "latency image stamp -> pose received: p50 " << fixed(latency["p50"], 1, 1, "ms") << ", p99 "
      << fixed(latency["p99"], 1, 1, "ms") << ", max " << fixed(latency["max"], 1, 1, "ms") << " ("
      << latency.value("count", 0) << " poses)\n";
  std::ostringstream dropped;
  for (const json& s : summary.at("services")) {
    if (s.at("dropped").empty()) continue;
    dropped << "  " << s.value("name", "?") << ":";
    for (const auto& [reason, n] : s.at("dropped").items()) dropped << " " << reason << " " << n.get<std::uint64_t>();
    dropped << "\n";
  }
  out << "dropped input (last heartbeat): " << (dropped.str().empty() ? "none\n" : "\n" + dropped.str());
  // The fusion services' tracks: poses gated out (not published), tracks restarted, poses coasted.
  std::ostringstream gated;
  for (const json& s : summary.at("services")) {
    const json& c = s.at("counters");
    if (!c.contains("track.outlier")) continue;
    const auto count = [&](const std::string& name) { return c.value(name, std::uint64_t{0}); };
    const auto track = [&](const std::string& prefix) {
      const auto outliers = count(prefix + "outlier"), restarts = count(prefix + "reinitialised");
      std::ostringstream line;
      line << outliers << " gated out, " << restarts << " restarts of "
           << count(prefix + "consistent") + count(prefix + "started") + outliers + restarts;
      return line.str();
    };
    gated << "  " << s.value("name", "?") << ": primary " << track("track.");
    for (const char* other : {"rig", "seed"})
      if (c.contains(std::string("track.") + other + ".outlier")) gated << "; " << other << " " << track(std::string("track.") + other + ".");
    const auto recoveries = count("coasted.recoveries");
    gated << "; " << count("coasted.poses") << " poses coasted, " << recoveries << " returns to measured";
    if (recoveries > 0)
      gated << " (mean correction " << std::fixed << std::setprecision(1)
            << static_cast<double>(count("coasted.correction_mm_total")) / static_cast<double>(recoveries) << " mm)";
    gated << "; not sure enough to publish: rig " << count("skipped.uncertain_rig") << ", seed "
          << count("skipped.uncertain_seed") << "; disagreeing with the primary: rig " << count("skipped.disagreeing_rig")
          << ", seed " << count("skipped.disagreeing_seed") << "; ambiguous target observations not chained "
          << count("chain.ambiguous") << "\n";
  }
  if (!gated.str().empty()) out << "poses checked against each vehicle's track (last heartbeat):\n" << gated.str();
  // The fleet's fused map as each fusion service holds it: equal digests, equal maps.
  std::ostringstream fleet;
  std::set<std::uint64_t> digests;
  for (const json& s : summary.at("services")) {
    const json& c = s.at("counters");
    if (!c.contains("map.digest")) continue;
    const auto digest = c.value("map.digest", std::uint64_t{0});
    digests.insert(digest);
    fleet << "  " << s.value("name", "?") << ": digest " << mapping::digestToHex(digest) << ", "
          << c.value("map.records", std::uint64_t{0}) << " records, " << c.value("map.conflicts", std::uint64_t{0})
          << " in conflict\n";
  }
  if (!fleet.str().empty())
    out << "fused target map (last heartbeat; " << (digests.size() == 1 ? "the same on every fusion service" : "differing")
        << "):\n" << fleet.str();
  const json& died = summary.at("services_died");
  out << "services: " << summary.at("services").size() << ", ";
  if (died.empty()) {
    out << "none died\n";
  } else {
    out << "died:";
    for (const json& s : summary.at("services"))
      if (s.value("died", false)) out << " " << s.value("name", "?") << " (" << s.value("ended", "?") << ")";
    out << "\n";
  }
  return out.str();
}

}  // namespace daisy::tools
