#pragma once
/// The mothership's fusion (the UAV paper, seeds/001): per image of the mothership's camera and per drone,
/// the regulation errors e_v, e_ω of the drone against its desired pose, expressed in the a-priori view
/// I_R (eqs. (20)-(41), common/geometry/uav_regulation), with their covariance from the corners' pixel
/// noise, and the drone's pose in G from the surveyed reference object. No DDS.
///
/// What is known, as in the paper: the reference object F* (surveyed, so T_G_F* and its size), each
/// drone's target F (same shape as F*, its code and where it sits on the drone, T_V_F), the camera's
/// intrinsics, and the goal (uav_goal.hpp). R*_r, the rotation of F* in I_R (Remark 1), is the goal's
/// when it knows it (a goal rendered from a scenario does), else the pose of F* in the goal image from its
/// corners and known size; z*_r1 always comes from that pose.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fusion/uav_goal.hpp"
#include "geometry/camera.hpp"
#include "scenario/scenario.hpp"
#include "transport/messages.hpp"

namespace daisy::services::fusion {

struct UavDrone {
  std::string name;
  std::uint64_t uav_id = 0;     ///< stableId(name)
  std::uint64_t target_id = 0;  ///< targetKey of the target it carries
  geometry::Pose T_V_F = geometry::Pose::Identity();
};

struct UavSite {
  std::string mothership;
  std::string camera_name;
  std::uint64_t camera_id = 0;
  std::uint64_t mothership_id = 0;
  geometry::CameraModel camera;
  geometry::Pose T_V_C = geometry::Pose::Identity();  ///< the mothership's camera on the mothership
  std::string reference_name;
  std::uint64_t reference_id = 0;
  geometry::Pose T_G_Fstar = geometry::Pose::Identity();
  double target_width_m = 0, target_height_m = 0;  ///< F* and every F (the paper: s_1i = s_2i)
  std::vector<UavDrone> drones;
};

struct UavSiteResult {
  std::optional<UavSite> site;
  std::string error;
};

/// True when `vehicle` regulates drones: an air vehicle with a camera in a scenario where other vehicles
/// carry targets.
bool isMothership(const scenario::Scenario& scenario, const std::string& vehicle);

/// The mothership `vehicle`'s site: its first camera, the reference object (the surveyed fixed target of
/// the goal image) and every other vehicle carrying an AprilTag as a drone. Fails, naming the problem,
/// when a drone's target or the reference object is not in the goal, the shapes differ, or the goal was
/// taken with other intrinsics than the camera's.
UavSiteResult uavSiteFrom(const scenario::Scenario& scenario, const std::string& vehicle, const UavGoal& goal);

struct UavOptions {
  /// A drone whose e_v or e_ω has a standard deviation above this (any component) is ambiguous.
  double max_sigma = 0.05;
  /// Covariance of (e_v, e_ω) by numeric differentiation over every corner (current and goal).
  bool covariance = true;
  /// The paper's level drones (π parallel to π*) imposed on the rotations too (regulationErrorFromImages).
  bool level = true;
};

/// What one image gives: an error per drone (tracked, lost or ambiguous) and the poses in G of the
/// tracked drones and of the mothership.
struct UavOutcome {
  std::vector<msg::UavError> errors;
  std::vector<msg::VehiclePose> poses;
};

class UavCore {
 public:
  /// Throws std::invalid_argument when the reference object's pose in I_R cannot be found from the goal.
  UavCore(UavSite site, UavGoal goal, UavOptions options = {});

  /// The features of one image of the mothership's camera (others: empty outcome).
  UavOutcome onFeatures(const msg::FrameFeatures& features) const;

  const UavSite& site() const { return site_; }
  /// T_IR_F*: the reference object in I_R, from the goal.
  const geometry::Pose& referenceInGoal() const { return T_IR_Fstar_; }
  std::uint64_t sourceId() const { return source_id_; }

 private:
  UavSite site_;
  UavGoal goal_;
  UavOptions options_;
  geometry::Pose T_IR_Fstar_ = geometry::Pose::Identity();
  double z_star_r1_ = 0;
  std::uint64_t source_id_ = 0;
};

}  // namespace daisy::services::fusion
