#pragma once
/// A mothership scenario flown in-process in closed loop at the camera's rate: the simulator's vehicles
/// (sim::SimCore: the mothership on its path, the drones flown by their commands) -> render the
/// mothership's camera (vision::Renderer, the scenario's noise, each drone's tag where the drone is) ->
/// detect (vision::StreamAprilTagDetector) -> UAV homography core -> UAV fusion core -> servo (commandFor) ->
/// the simulator's drones, as the services do over DDS. Records the error of every pose the fusion core
/// publishes, the NEES of each drone's regulation errors against the true ones, and where each drone ends
/// against its desired pose.

#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "fusion/uav_core.hpp"
#include "geometry/rotation.hpp"
#include "geometry/uav_regulation.hpp"
#include "homography/uav_goal.hpp"
#include "homography/uav_homography_core.hpp"
#include "runtime/detection_message.hpp"
#include "runtime/ids.hpp"
#include "runtime/localization_messages.hpp"
#include "scenario/truth.hpp"
#include "servo/servo_core.hpp"
#include "sim/sim_core.hpp"
#include "uav_test_support.hpp"
#include "vision/renderer.hpp"
#include "vision/stream_detector.hpp"

namespace daisy::services::fusion::testing {

struct UavPoseErrors {
  int count = 0;
  double max_position_m = 0, max_rotation_rad = 0, sum_nees = 0;
  void add(const localization::VehicleEstimate& e, const geometry::Pose& truth) {
    const double e_p = (e.T_G_V.translation() - truth.translation()).norm();
    max_position_m = std::max(max_position_m, e_p);
    max_rotation_rad = std::max(max_rotation_rad, geometry::rotationAngle(e.T_G_V.linear() * truth.linear().transpose()));
    const mapping::Vector6 d = mapping::poseDifference(e.T_G_V, truth);
    sum_nees += d.dot(e.covariance.ldlt().solve(d));
    ++count;
  }
  double meanNees() const { return count ? sum_nees / count : 0; }
};

/// NEES of the regulation errors against the true ones: e_v (3 degrees of freedom) and the yaw part of e_ω
/// (1; with level drones imposed, e_ω's roll and pitch parts are zero by construction).
struct RegulationNees {
  int count = 0;
  double sum_v = 0, sum_w = 0;
  void add(const localization::UavErrorEstimate& e, const geometry::uav::TrueRegulationError& truth) {
    const Eigen::Vector3d dv = e.e_v - truth.e_v;
    sum_v += dv.dot(e.covariance.topLeftCorner<3, 3>().ldlt().solve(dv));
    const double dw = e.e_omega.z() - truth.e_w.z();
    sum_w += dw * dw / e.covariance(5, 5);
    ++count;
  }
  double meanV() const { return count ? sum_v / count : 0; }
  double meanW() const { return count ? sum_w / count : 0; }
};

struct DroneFigures {
  std::string id;
  UavPoseErrors poses;
  RegulationNees errors;
  int tracked = 0, lost = 0, ambiguous = 0;
  double end_position_m = 0, end_rotation_rad = 0;  ///< true pose at the end against the desired one
};

struct MothershipFigures {
  int frames = 0;
  UavPoseErrors mothership;
  std::vector<DroneFigures> drones;
};

inline MothershipFigures replayMothership(const scenario::Scenario& site) {
  const scenario::Vehicle& mother = site.vehicles.front();
  const scenario::Camera& camera = mother.cameras.front();
  auto goal = homography::goalFromScenario(site, camera.id);
  if (!goal.goal) throw std::runtime_error("goal: " + goal.error);
  const localization::GoalContents contents = homography::contentsOf(*goal.goal);
  const auto uav_site = localization::uavSiteFrom(site, mother.id, &contents);
  if (!uav_site.site) throw std::runtime_error(uav_site.error);
  const homography::UavHomographyCore homography(*uav_site.site, *goal.goal);
  UavCore fusion(*uav_site.site);
  sim::SimCore sim(site, 0);
  vision::Renderer renderer(site.targets, vision::renderOptionsFrom(site.noise));
  std::map<std::string, vision::StreamAprilTagDetector> detectors;  // one per camera stream, as daisy-feature
  const servo::ServoGains gains;
  const std::uint64_t servo_id = runtime::stableId("servo");

  MothershipFigures figures;
  std::map<std::uint64_t, std::size_t> drone_index;   // uav_id -> figures.drones
  std::map<std::uint64_t, std::size_t> vehicle_of;    // uav_id -> site.vehicles
  std::map<std::uint64_t, Eigen::Vector3d> s_11;      // uav_id -> the drone target's point 1 in F
  for (std::size_t v = 0; v < site.vehicles.size(); ++v) {
    const std::uint64_t id = runtime::stableId(site.vehicles[v].id);
    vehicle_of[id] = v;
    if (!site.vehicles[v].commanded) continue;
    drone_index[id] = figures.drones.size();
    figures.drones.push_back(DroneFigures{site.vehicles[v].id, {}, {}, 0, 0, 0, 0, 0});
  }
  std::map<std::uint64_t, const scenario::Target*> tag_of;  // uav_id -> the drone's target
  for (const auto& t : site.targets)
    if (t.mounted()) {
      s_11[runtime::stableId(t.mounted_on)] = scenario::targetCornersInTarget(t)[0];
      tag_of[runtime::stableId(t.mounted_on)] = &t;
    }
  const auto trueErrors = [&](std::uint64_t uav_id, const Pose& T_G_V) {
    return trueRegulationErrors(site, *tag_of.at(uav_id), T_G_V,
                                *site.vehicles[vehicle_of.at(uav_id)].desired_pose, uav_site.site->T_G_Fstar);
  };

  sim::TickSchedule schedule(site, sim::lastWaypointTime(site));
  std::uint64_t frame = 0;
  while (const auto tick = schedule.next()) {
    sim.truthAt(*tick);  // moves every vehicle to the tick
    const double t = static_cast<double>(tick->t_ns) * 1e-9;
    const auto& vehicles = sim.vehicles();
    for (std::size_t i = 0; i < site.targets.size(); ++i) {
      const auto& target = site.targets[i];
      if (!target.mounted()) continue;
      renderer.setTargetPose(i, vehicles[vehicle_of.at(runtime::stableId(target.mounted_on))].T_G_V() * target.T_V_T);
    }
    const geometry::Pose T_G_C = vehicles.front().T_G_V() * camera.T_V_C;
    const auto image = renderer.render(camera.intrinsics, T_G_C, ++frame);
    const auto detections = detectors[camera.id].detect(image.image, camera.intrinsics);
    if (!detections.ok()) throw std::runtime_error(detections.reason);
    ++figures.frames;
    msg::FrameFeatures f;
    f.camera_id = runtime::stableId(camera.id);
    f.vehicle_id = runtime::stableId(mother.id);
    f.stamp_ns = tick->t_ns + 1;  // a stamp of 0 means none
    f.sequence_number = frame;
    for (const auto& d : detections.detections)
      if (const auto o = runtime::observationOf(d)) f.targets.push_back(*o);
    for (const auto& sample : homography.onFeatures(runtime::toFrameObservations(f))) {
      const UavOutcome outcome = fusion.onHomography(sample);
      for (const auto& e : outcome.errors) {
        auto& drone = figures.drones.at(drone_index.at(e.uav_id));
        drone.tracked += e.status == localization::UavTrack::kTracked;
        drone.lost += e.status == localization::UavTrack::kLost;
        drone.ambiguous += e.status == localization::UavTrack::kAmbiguous;
        if (e.status == localization::UavTrack::kTracked && e.covariance(5, 5) > 0)
          drone.errors.add(e, trueErrors(e.uav_id, vehicles[vehicle_of.at(e.uav_id)].T_G_V()));
        const msg::VelocityCommand command =
            servo::commandFor(runtime::toMessage(e, fusion.sourceId()), s_11.at(e.uav_id), gains, servo_id);
        sim.command(command, t);
      }
      for (const auto& p : outcome.poses) {
        const geometry::Pose truth = vehicles[vehicle_of.at(p.vehicle_id)].T_G_V();
        if (p.vehicle_id == runtime::stableId(mother.id)) {
          figures.mothership.add(p.estimate, truth);
        } else {
          figures.drones.at(drone_index.at(p.vehicle_id)).poses.add(p.estimate, truth);
        }
      }
    }
  }
  for (auto& drone : figures.drones) {
    const auto& v = sim.vehicles()[vehicle_of.at(runtime::stableId(drone.id))];
    const geometry::Pose& desired = *v.vehicle().desired_pose;
    drone.end_position_m = (v.T_G_V().translation() - desired.translation()).norm();
    drone.end_rotation_rad = geometry::rotationAngle(v.T_G_V().linear() * desired.linear().transpose());
  }
  return figures;
}

}  // namespace daisy::services::fusion::testing
