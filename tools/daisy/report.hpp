#pragma once
/// What `daisy demo` records of a run and the report it writes and prints.
/// Pure logic: messages come in as plain structs with their receive time, truth comes from a function,
/// so truth can later come from daisy/sim/truth (drones moved by commands) instead of the
/// scenario's trajectories. Thread-safe: the add*() calls may come from DDS callbacks.

#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "geometry/camera.hpp"
#include "scenario/scenario.hpp"
#include "transport/messages.hpp"

namespace daisy::tools {

/// The true T_G_V of a vehicle (by name) at scenario time t_s; nullopt when unknown.
using VehicleTruthFn = std::function<std::optional<geometry::Pose>(const std::string& vehicle, double t_s)>;

/// Truth from the scenario's trajectories (scenario::vehiclePoseAt), the simulator's truth for every
/// scenario-driven vehicle. `scenario` must outlive the function.
VehicleTruthFn scenarioTruth(const scenario::Scenario& scenario);

/// How a run was started.
struct RunInfo {
  std::string scenario_name;
  std::string dds;                 ///< fastdds | cyclonedds | mixed
  std::string estimator = "rig";   ///< the fusion services' primary estimator: rig | seed
  std::int64_t epoch_ns = 0;       ///< stamp of scenario time 0
  double rate = 1.0;               ///< simulated seconds per wall second
  std::uint32_t domain = 0;
};

/// One supervised process as it ended (or still ran when the report was built).
struct ServiceRecord {
  std::string name;     ///< instance name, e.g. "feature/wmr1-fwd"
  int pid = 0;
  std::string ended;    ///< "running", "exit 0", "signal 9 (Killed)", ...
  bool died = false;    ///< ended before daisy asked it to stop (and was not the simulator's normal end)
  int restarts = 0;
};

/// Figures of one estimator of one vehicle against truth.
/// Figures of one estimator of one vehicle against truth. The measured poses' errors and latency; the
/// coasted ones (no target in view, status coasted) are counted apart with their worst error.
struct EstimatorFigures {
  std::size_t poses = 0;
  std::optional<double> position_rmse_m, position_max_m, yaw_rmse_deg, yaw_max_deg, rotation_rmse_deg;
  std::optional<double> latency_p50_ms, latency_p99_ms;
  std::size_t coasted = 0;
  std::optional<double> coasted_position_max_m;
};

/// Targets of one vehicle's map against truth.
struct TargetFigures {
  std::size_t unknown_seen = 0;        ///< non-surveyed targets detected in >= 1 frame of the vehicle
  std::size_t unknown_seen_5 = 0;      ///< ... in >= 5 frames
  std::size_t chained = 0;             ///< non-surveyed targets with status chained or calibrated
  std::size_t calibrated = 0;
  std::size_t chained_of_seen_5 = 0;   ///< of unknown_seen_5, how many are chained or calibrated
  std::size_t within_3cm_of_seen_5 = 0;  ///< of unknown_seen_5, chained within 3 cm of truth
  std::optional<double> position_rmse_m, position_max_m;
  std::vector<std::string> missing;    ///< seen >= 5 times but not chained
};

struct VehicleFigures {
  std::string vehicle;
  std::string primary;  ///< rig | seed
  std::map<std::string, EstimatorFigures> estimators;  ///< "rig", "seed"
  TargetFigures targets;
};

/// Collects a run's messages and builds the report.
class RunRecorder {
 public:
  RunRecorder(const scenario::Scenario& scenario, RunInfo info);

  /// A pose from daisy/vehicle/pose, received at receive_ns (CLOCK_REALTIME).
  void addPose(const msg::VehiclePose& pose, std::int64_t receive_ns);
  /// A target estimate from daisy/map/targets: the newest revision per (target, source) is kept.
  void addTarget(const msg::TargetEstimate& estimate);
  /// Detections from daisy/features: counted per (vehicle, target).
  void addFeatures(const msg::FrameFeatures& features);
  /// A heartbeat: the newest per (service_id, instance_id) is kept.
  void addHeartbeat(const msg::Heartbeat& heartbeat);
  /// A regulation error from daisy/uav/error.
  void addUavError(const msg::UavError& error, std::int64_t receive_ns);
  /// A velocity command from daisy/uav/command (its latency from the image stamp is reported).
  void addCommand(const msg::VelocityCommand& command, std::int64_t receive_ns);
  /// The simulator's truth of vehicles and drones, kept per stamp: a commanded drone's truth exists only
  /// there.
  void addTruth(const msg::SimTruth& truth);
  /// T_G_V of `vehicle` at scenario time t_s as the simulator published it (within 1 ms), else nullopt.
  std::optional<geometry::Pose> recordedTruth(const std::string& vehicle, double t_s) const;
  void setServices(std::vector<ServiceRecord> services);
  /// Replaces the run info (the domain and the epoch are known only after the recorder exists); the
  /// primary estimator must not change.
  void setInfo(const RunInfo& info);

  std::size_t poseCount() const;
  /// Pids of services whose heartbeat was seen.
  std::vector<std::uint32_t> heartbeatPids() const;

  /// Scenario time of a stamp: (stamp - epoch) / 1e9.
  double scenarioTime(std::int64_t stamp_ns) const;
  /// Wall time the frame of `stamp_ns` was simulated at: epoch + (stamp - epoch) / rate.
  std::int64_t frameWallNs(std::int64_t stamp_ns) const;

  /// The report: scenario, dds, poses (primary estimator, in arrival order), targets, uav,
  /// latency_ms, summary. Errors use `truth` for vehicles and the scenario file for targets.
  nlohmann::json buildReport(const VehicleTruthFn& truth) const;

  /// The per-vehicle figures the report's summary holds.
  std::vector<VehicleFigures> vehicleFigures(const VehicleTruthFn& truth) const;

 private:
  struct PoseRecord {
    msg::VehiclePose pose;
    std::int64_t receive_ns = 0;
  };
  struct UavRecord {
    msg::UavError error;
    std::int64_t receive_ns = 0;
  };
  struct CommandRecord {
    msg::VelocityCommand command;
    std::int64_t receive_ns = 0;
  };
  /// Which vehicle and estimator a source_id stands for.
  struct Source {
    std::string vehicle;
    std::string method;  ///< rig | seed
    bool primary = false;
  };
  std::optional<Source> sourceOf(std::uint64_t source_id) const;
  /// Per drone: convergence time, final errors, final true pose against the desired one, estimate
  /// RMSE; and the latency image stamp -> velocity command. Called with mutex_ held.
  nlohmann::json uavSummary(const VehicleTruthFn& truth) const;
  std::string vehicleName(std::uint64_t vehicle_id) const;
  const scenario::Target* targetOf(std::uint64_t target_id, const std::string& name) const;

  const scenario::Scenario& scenario_;
  RunInfo info_;
  std::map<std::uint64_t, Source> sources_;
  std::map<std::uint64_t, std::string> vehicle_names_;
  std::map<std::uint64_t, const scenario::Target*> targets_by_key_;

  mutable std::mutex mutex_;
  std::vector<PoseRecord> poses_;
  std::map<std::pair<std::uint64_t, std::uint64_t>, msg::TargetEstimate> targets_;
  std::map<std::pair<std::uint64_t, std::uint64_t>, std::uint64_t> sightings_;  ///< (vehicle, target)
  std::map<std::pair<std::uint64_t, std::uint64_t>, msg::Heartbeat> heartbeats_;
  std::vector<UavRecord> uav_;
  std::vector<CommandRecord> commands_;
  mutable std::mutex truth_mutex_;  ///< truth_ only: buildReport's truth function reads it under mutex_
  std::map<std::string, std::map<std::int64_t, geometry::Pose>> truth_;  ///< vehicle -> stamp -> T_G_V
  std::vector<ServiceRecord> services_;
};

/// "surveyed", "chained", "calibrated", "unknown", "retired".
const char* targetStatusName(msg::TargetStatus status);

/// A summary a person can read, from a report built by RunRecorder::buildReport.
std::string summaryText(const nlohmann::json& report);

}  // namespace daisy::tools
