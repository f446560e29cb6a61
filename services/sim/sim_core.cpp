#include "sim/sim_core.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "runtime/ids.hpp"
#include "scenario/truth.hpp"

namespace daisy::sim {

std::int64_t TickSchedule::Stream::t_ns() const {
  return static_cast<std::int64_t>(std::llround(static_cast<double>(k) * 1e9 / rate_hz));
}

TickSchedule::TickSchedule(const scenario::Scenario& scenario, double duration_s)
    : end_ns_(static_cast<std::int64_t>(std::llround(duration_s * 1e9))) {
  for (std::size_t v = 0; v < scenario.vehicles.size(); ++v) {
    const auto& cameras = scenario.vehicles[v].cameras;
    for (std::size_t c = 0; c < cameras.size(); ++c) {
      if (cameras[c].rate_hz > 0) streams_.push_back({CameraRef{v, c}, cameras[c].rate_hz, 0});
    }
  }
}

std::optional<Tick> TickSchedule::next() {
  std::int64_t t_min = std::numeric_limits<std::int64_t>::max();
  for (const auto& s : streams_) t_min = std::min(t_min, s.t_ns());
  if (streams_.empty() || t_min > end_ns_) return std::nullopt;
  Tick tick;
  tick.t_ns = t_min;
  for (auto& s : streams_) {
    if (s.t_ns() != t_min) continue;
    tick.due.push_back(s.camera);
    ++s.k;
  }
  return tick;
}

double lastWaypointTime(const scenario::Scenario& scenario) {
  double t = 0;
  for (const auto& vehicle : scenario.vehicles) {
    if (!vehicle.trajectory.empty()) t = std::max(t, vehicle.trajectory.back().t_s);
  }
  return t;
}

SimVehicle::SimVehicle(const scenario::Vehicle& vehicle) : vehicle_(&vehicle) { advanceTo(0.0); }

void SimVehicle::advanceTo(double t_s) {
  // Central differences of the trajectory; piecewise-linear motion makes them exact between waypoints.
  constexpr double kHalfStep_s = 1e-3;
  T_G_V_ = scenario::vehiclePoseAt(*vehicle_, t_s);
  const geometry::Pose before = scenario::vehiclePoseAt(*vehicle_, t_s - kHalfStep_s);
  const geometry::Pose after = scenario::vehiclePoseAt(*vehicle_, t_s + kHalfStep_s);
  v_G_ = (after.translation() - before.translation()) / (2 * kHalfStep_s);
  const Eigen::AngleAxisd turn(after.linear() * before.linear().transpose());
  w_G_ = turn.axis() * turn.angle() / (2 * kHalfStep_s);
}

msg::Pose toMsgPose(const geometry::Pose& T) {
  msg::Pose out;
  Eigen::Quaterniond q(T.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  out.position_m = {T.translation().x(), T.translation().y(), T.translation().z()};
  out.quaternion_wxyz = {q.w(), q.x(), q.y(), q.z()};
  return out;
}

SimCore::SimCore(const scenario::Scenario& scenario, std::int64_t epoch_ns, std::string source_name)
    : scenario_(&scenario), epoch_ns_(epoch_ns), source_id_(runtime::stableId(source_name)) {
  vehicles_.reserve(scenario.vehicles.size());
  for (const auto& vehicle : scenario.vehicles) vehicles_.emplace_back(vehicle);
}

std::vector<msg::SimTruth> SimCore::truthAt(const Tick& tick) {
  const double t_s = static_cast<double>(tick.t_ns) * 1e-9;
  const std::int64_t stamp_ns = epoch_ns_ + tick.t_ns;
  for (auto& vehicle : vehicles_) vehicle.advanceTo(t_s);

  std::vector<msg::SimTruth> out;
  out.reserve(scenario_->targets.size() + vehicles_.size() + tick.due.size());
  auto add = [&](msg::EntityKind kind, const std::string& name, const geometry::Pose& T_G_E,
                 const Eigen::Vector3d& v_G, const Eigen::Vector3d& w_G) {
    msg::SimTruth truth;
    truth.entity_id = runtime::stableId(name);
    truth.source_id = source_id_;
    truth.kind = kind;
    truth.name = name;
    truth.stamp_ns = stamp_ns;
    truth.T_G_E = toMsgPose(T_G_E);
    truth.linear_velocity_mps = {v_G.x(), v_G.y(), v_G.z()};
    truth.angular_velocity_radps = {w_G.x(), w_G.y(), w_G.z()};
    out.push_back(std::move(truth));
  };
  for (const auto& target : scenario_->targets) {
    add(msg::EntityKind::kTarget, target.id, target.T_G_T, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  }
  for (const auto& vehicle : vehicles_) {
    add(msg::EntityKind::kVehicle, vehicle.vehicle().id, vehicle.T_G_V(), vehicle.linearVelocity_G(),
        vehicle.angularVelocity_G());
  }
  for (const CameraRef& ref : tick.due) {
    const SimVehicle& vehicle = vehicles_[ref.vehicle_index];
    const scenario::Camera& camera = vehicle.vehicle().cameras[ref.camera_index];
    const geometry::Pose T_G_C = vehicle.T_G_V() * camera.T_V_C;
    // Rigid body: the camera's origin moves with v + w x (R_G_V t_V_C).
    const Eigen::Vector3d lever_G = vehicle.T_G_V().linear() * camera.T_V_C.translation();
    add(msg::EntityKind::kCamera, camera.id, T_G_C,
        vehicle.linearVelocity_G() + vehicle.angularVelocity_G().cross(lever_G), vehicle.angularVelocity_G());
  }
  return out;
}

}  // namespace daisy::sim
