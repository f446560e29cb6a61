#include "sim/sim_core.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "runtime/ids.hpp"
#include "runtime/pose_message.hpp"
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

SimVehicle::SimVehicle(const scenario::Vehicle& vehicle, std::uint64_t seed) : vehicle_(&vehicle) {
  if (vehicle.commanded) {
    const geometry::Pose start = scenario::vehiclePoseAt(vehicle, 0.0);
    position_G_ = start.translation();
    const Eigen::Vector3d x = start.linear().col(0);
    yaw_ = std::atan2(x.y(), x.x());
    noise_state_ = seed ^ runtime::stableId(vehicle.id);
  }
  advanceTo(0.0);
}

namespace {

/// splitmix64: the tilt noise is reproducible from the seed alone.
std::uint64_t nextRandom(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// A standard normal draw (Box-Muller).
double normal(std::uint64_t& state) {
  const double u1 = (static_cast<double>(nextRandom(state) >> 11) + 0.5) * 0x1.0p-53;
  const double u2 = static_cast<double>(nextRandom(state) >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

}  // namespace

void SimVehicle::command(const Eigen::Vector3d& v_V, const Eigen::Vector3d& w_V, double t_s) {
  if (!vehicle_->commanded) return;
  advanceTo(std::max(t_s, t_s_));
  command_v_V_ = v_V;
  command_w_V_ = w_V;
  command_t_s_ = t_s;
}

void SimVehicle::advanceTo(double t_s) {
  if (vehicle_->commanded) {
    // Exact for a constant command: yaw turns at w_z while the body-frame velocity turns with it.
    const double dt = std::max(0.0, t_s - t_s_);
    const bool fresh = t_s - command_t_s_ <= kCommandTimeout_s;
    const Eigen::Vector3d v = fresh ? command_v_V_ : Eigen::Vector3d::Zero();
    const double w_z = fresh ? command_w_V_.z() : 0.0;
    const Eigen::Vector2d v_xy(v.x(), v.y());
    const double yaw_end = yaw_ + w_z * dt;
    Eigen::Vector2d shift;
    if (std::abs(w_z * dt) < 1e-9) {
      shift = Eigen::Rotation2Dd(yaw_) * v_xy * dt;
    } else {
      // The integral of R(yaw + w t) v over dt is (R(yaw_end) - R(yaw)) J^T v / w, J the 90 degree turn.
      const Eigen::Matrix2d J = Eigen::Rotation2Dd(M_PI / 2).toRotationMatrix();
      shift = (Eigen::Rotation2Dd(yaw_end).toRotationMatrix() - Eigen::Rotation2Dd(yaw_).toRotationMatrix()) *
              J.transpose() * v_xy / w_z;
    }
    position_G_ += Eigen::Vector3d(shift.x(), shift.y(), v.z() * dt);
    yaw_ = yaw_end;
    t_s_ = std::max(t_s_, t_s);
    const Eigen::Matrix3d level = Eigen::AngleAxisd(yaw_, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    v_G_ = level * v;
    w_G_ = Eigen::Vector3d(0, 0, w_z);
    // A command at the current time (dt 0) changes the velocity, not the pose the camera saw: the tilt is
    // drawn again only when time moves on.
    if (dt > 0 && vehicle_->tilt_noise_rad > 0) {
      const double roll = vehicle_->tilt_noise_rad * normal(noise_state_);
      const double pitch = vehicle_->tilt_noise_rad * normal(noise_state_);
      tilt_ = (Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                  .toRotationMatrix();
    }
    T_G_V_ = geometry::Pose::Identity();
    T_G_V_.linear() = level * tilt_;
    T_G_V_.translation() = position_G_;
    return;
  }
  // Central differences of the trajectory; piecewise-linear motion makes them exact between waypoints.
  constexpr double kHalfStep_s = 1e-3;
  T_G_V_ = scenario::vehiclePoseAt(*vehicle_, t_s);
  const geometry::Pose before = scenario::vehiclePoseAt(*vehicle_, t_s - kHalfStep_s);
  const geometry::Pose after = scenario::vehiclePoseAt(*vehicle_, t_s + kHalfStep_s);
  v_G_ = (after.translation() - before.translation()) / (2 * kHalfStep_s);
  const Eigen::AngleAxisd turn(after.linear() * before.linear().transpose());
  w_G_ = turn.axis() * turn.angle() / (2 * kHalfStep_s);
}

SimCore::SimCore(const scenario::Scenario& scenario, std::int64_t epoch_ns, std::string source_name)
    : scenario_(&scenario), epoch_ns_(epoch_ns), source_id_(runtime::stableId(source_name)),
      source_name_(std::move(source_name)) {
  vehicles_.reserve(scenario.vehicles.size());
  for (const auto& vehicle : scenario.vehicles) {
    vehicles_.emplace_back(vehicle, scenario.noise.seed);
    odometry_.emplace_back();
    if (vehicle.odometry)
      odometry_.back().emplace(vehicle, runtime::stableId(source_name_ + "/odometry/" + vehicle.id));
  }
}

std::vector<msg::Odometry> SimCore::odometryAt(const Tick& tick) {
  std::vector<msg::Odometry> out;
  for (std::size_t i = 0; i < vehicles_.size(); ++i)
    if (odometry_[i]) out.push_back(odometry_[i]->sampleAt(epoch_ns_ + tick.t_ns, vehicles_[i].T_G_V()));
  return out;
}

bool SimCore::command(const msg::VelocityCommand& command, double t_s) {
  for (SimVehicle& vehicle : vehicles_) {
    const scenario::Vehicle& v = vehicle.vehicle();
    if (!v.commanded || runtime::stableId(v.id) != command.uav_id) continue;
    // The command is the twist of the drone's target F in F; V's origin moves with v_F + w x (p_V - p_F).
    geometry::Pose T_V_F = geometry::Pose::Identity();
    for (const auto& target : scenario_->targets)
      if (target.mounted_on == v.id) {
        T_V_F = target.T_V_T;
        break;
      }
    // Only the yaw rate is flown (SimVehicle), so only it moves V's origin relative to F's.
    const Eigen::Vector3d w_V = T_V_F.linear() * Eigen::Vector3d(command.angular_radps.data());
    const Eigen::Vector3d v_V = T_V_F.linear() * Eigen::Vector3d(command.linear_mps.data()) +
                                Eigen::Vector3d(0, 0, w_V.z()).cross(-T_V_F.translation());
    vehicle.command(v_V, w_V, std::max(t_s, t_s_));
    return true;
  }
  return false;
}

std::vector<msg::SimTruth> SimCore::truthAt(const Tick& tick) {
  const double t_s = static_cast<double>(tick.t_ns) * 1e-9;
  const std::int64_t stamp_ns = epoch_ns_ + tick.t_ns;
  for (auto& vehicle : vehicles_) vehicle.advanceTo(t_s);
  t_s_ = t_s;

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
    truth.T_G_E = runtime::toMessage(T_G_E);
    truth.linear_velocity_mps = {v_G.x(), v_G.y(), v_G.z()};
    truth.angular_velocity_radps = {w_G.x(), w_G.y(), w_G.z()};
    out.push_back(std::move(truth));
  };
  for (const auto& target : scenario_->targets) {
    const SimVehicle* carrier = nullptr;
    for (const auto& vehicle : vehicles_)
      if (vehicle.vehicle().id == target.mounted_on) carrier = &vehicle;
    if (carrier == nullptr) {
      add(msg::EntityKind::kTarget, target.id, target.T_G_T, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
      continue;
    }
    const Eigen::Vector3d lever_G = carrier->T_G_V().linear() * target.T_V_T.translation();
    add(msg::EntityKind::kTarget, target.id, carrier->T_G_V() * target.T_V_T,
        carrier->linearVelocity_G() + carrier->angularVelocity_G().cross(lever_G), carrier->angularVelocity_G());
  }
  for (const auto& vehicle : vehicles_) {
    add(vehicle.vehicle().commanded ? msg::EntityKind::kUav : msg::EntityKind::kVehicle, vehicle.vehicle().id,
        vehicle.T_G_V(), vehicle.linearVelocity_G(), vehicle.angularVelocity_G());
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
