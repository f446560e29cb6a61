#pragma once
/// The simulator's pure logic: the tick schedule (the union of every camera's frame times k / rate_hz)
/// and the truth published at each tick (SimTruth for every target, every vehicle, and every camera
/// whose frame is due, in that order). No DDS, no clock: the node sleeps and writes.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "scenario/scenario.hpp"
#include "sim/wheel_odometry.hpp"
#include "transport/messages.hpp"

namespace daisy::sim {

/// A camera by its indices in Scenario::vehicles and Vehicle::cameras.
struct CameraRef {
  std::size_t vehicle_index = 0;
  std::size_t camera_index = 0;
  bool operator==(const CameraRef& o) const {
    return vehicle_index == o.vehicle_index && camera_index == o.camera_index;
  }
};

/// One instant of the simulation: scenario time since t = 0 (ns) and the cameras whose frame is due.
struct Tick {
  std::int64_t t_ns = 0;
  std::vector<CameraRef> due;  ///< scenario order
};

/// The merged frame times of all cameras: camera c has frames at t = k / rate_hz (k = 0, 1, ...),
/// rounded to the nanosecond; cameras whose frames round to the same nanosecond share a tick.
/// Ticks run from t = 0 to `duration_s` inclusive.
class TickSchedule {
 public:
  /// Cameras with rate_hz <= 0 never tick. Precondition: duration_s >= 0.
  TickSchedule(const scenario::Scenario& scenario, double duration_s);

  /// The next tick, or nullopt after the last one.
  std::optional<Tick> next();

 private:
  struct Stream {
    CameraRef camera;
    double rate_hz = 0;
    std::int64_t k = 0;
    std::int64_t t_ns() const;
  };
  std::vector<Stream> streams_;
  std::int64_t end_ns_ = 0;
};

/// The scenario's last waypoint time over all vehicles (s): the default duration.
double lastWaypointTime(const scenario::Scenario& scenario);

/// State of one simulated vehicle: where it is and how fast it moves. A scripted vehicle follows its
/// trajectory (scenario::vehiclePoseAt). A commanded one (a drone) starts at its one waypoint and flies
/// the last velocity command as a multirotor does: level, with the command's linear velocity and its yaw
/// rate; roll and pitch rates are not flown. A command older than kCommandTimeout_s counts as zero.
class SimVehicle {
 public:
  static constexpr double kCommandTimeout_s = 0.5;
  /// `seed` draws the tilt noise of a commanded vehicle.
  explicit SimVehicle(const scenario::Vehicle& vehicle, std::uint64_t seed = 0);

  /// Moves the vehicle to scenario time t_s (non-decreasing between calls).
  void advanceTo(double t_s);
  /// Commanded vehicles: fly the twist of V (linear velocity of V's origin and angular velocity, both in
  /// V) from scenario time t_s on. Ignored for a scripted vehicle.
  void command(const Eigen::Vector3d& v_V, const Eigen::Vector3d& w_V, double t_s);

  const scenario::Vehicle& vehicle() const { return *vehicle_; }
  /// T_G_V at the last advanceTo.
  const geometry::Pose& T_G_V() const { return T_G_V_; }
  /// Velocity of V's origin in G (m/s) and angular velocity of V expressed in G (rad/s).
  const Eigen::Vector3d& linearVelocity_G() const { return v_G_; }
  const Eigen::Vector3d& angularVelocity_G() const { return w_G_; }

 private:
  const scenario::Vehicle* vehicle_;
  geometry::Pose T_G_V_ = geometry::Pose::Identity();
  // Commanded vehicles: the level pose (position, yaw), the time it was integrated to, the command.
  Eigen::Vector3d position_G_ = Eigen::Vector3d::Zero();
  double yaw_ = 0;
  double t_s_ = 0;
  Eigen::Vector3d command_v_V_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d command_w_V_ = Eigen::Vector3d::Zero();
  double command_t_s_ = -1e300;
  std::uint64_t noise_state_ = 0;
  Eigen::Matrix3d tilt_ = Eigen::Matrix3d::Identity();  ///< the tilt noise drawn when time last moved on
  Eigen::Vector3d v_G_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_G_ = Eigen::Vector3d::Zero();
};

/// Builds the SimTruth samples of each tick.
class SimCore {
 public:
  /// `scenario` must outlive the core. entity_id = stableId(name), source_id = stableId(source_name).
  SimCore(const scenario::Scenario& scenario, std::int64_t epoch_ns, std::string source_name = "sim");

  /// Advances every vehicle to the tick and returns, in order, one SimTruth per target
  /// (kind kTarget; a mounted target where its vehicle is), per vehicle (kVehicle, kUav for a commanded
  /// one) and per due camera (kCamera, T_G_E = T_G_V * T_V_C), stamped epoch_ns + tick.t_ns.
  std::vector<msg::SimTruth> truthAt(const Tick& tick);
  /// After truthAt(tick): the wheel odometry sample of each ground vehicle whose scenario gives odometry
  /// (source_id stableId(source_name + "/odometry/" + vehicle)), stamped as the tick's truth.
  std::vector<msg::Odometry> odometryAt(const Tick& tick);
  /// A velocity command for the commanded vehicle whose target is F (the twist of F in F), applied from
  /// scenario time t_s. False (and nothing applied) when uav_id names no commanded vehicle.
  bool command(const msg::VelocityCommand& command, double t_s);

  std::int64_t epochNs() const { return epoch_ns_; }
  const std::vector<SimVehicle>& vehicles() const { return vehicles_; }

 private:
  const scenario::Scenario* scenario_;
  std::int64_t epoch_ns_;
  double t_s_ = 0;
  std::uint64_t source_id_;
  std::vector<SimVehicle> vehicles_;
  std::string source_name_;
  /// By vehicle index; empty for vehicles without odometry.
  std::vector<std::optional<WheelOdometrySim>> odometry_;
};

}  // namespace daisy::sim
