// daisy-homography: per frame of one vehicle's cameras and per site target seen, the greenhouse
// paper's homographies against the target's reference view (topic daisy/homography); for a mothership,
// per drone the UAV paper's homographies against the reference object and the goal (daisy/uav/homography).
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>

#include "homography/homography_core.hpp"
#include "runtime/number_checks.hpp"
#include "homography/homography_node.hpp"
#include "homography/uav_homography_node.hpp"
#include "localization/site.hpp"
#include "localization/uav_site.hpp"
#include "runtime/localization_messages.hpp"
#include "runtime/service.hpp"

namespace {

using namespace daisy::services::homography;

/// --write-goal: the goal from --goal-image (a real goal image, taken by the mothership's camera) or
/// rendered from the scenario, saved for --goal.
int writeGoal(daisy::runtime::Service& service, const std::string& vehicle, const std::vector<std::string>& image_paths,
              const std::string& out) {
  const auto& scenario = service.requireScenario();
  UavGoal goal;
  if (image_paths.empty()) {
    goal = loadOrRenderGoal(scenario, vehicle, "");
  } else {
    const daisy::scenario::Camera* camera = nullptr;
    for (const auto& v : scenario.vehicles)
      if (v.id == vehicle && !v.cameras.empty()) camera = &v.cameras.front();
    if (camera == nullptr) throw std::runtime_error("vehicle " + vehicle + " has no camera in the scenario");
    std::vector<cv::Mat> images;
    for (const std::string& path : image_paths) {
      images.push_back(cv::imread(path, cv::IMREAD_GRAYSCALE));
      if (images.back().empty()) throw std::runtime_error("--goal-image: " + path + ": cannot read the image");
    }
    UavGoalResult result = goalFromImages(images, camera->intrinsics, "image " + image_paths.front());
    if (!result.goal) throw std::runtime_error("--goal-image: " + result.error);
    goal = std::move(*result.goal);
  }
  const daisy::localization::GoalContents contents = contentsOf(goal);
  const daisy::localization::UavSiteResult site = daisy::localization::uavSiteFrom(scenario, vehicle, &contents);
  if (!site.site) throw std::runtime_error("goal: " + site.error);
  if (const std::string error = saveGoalFile(goal, out); !error.empty()) throw std::runtime_error(error);
  service.log().info("goal with {} targets written to {} ({})", goal.targets.size(), out, goal.source);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace daisy;
  runtime::Service service("homography",
                           "Homographies of every target seen by one vehicle's cameras against the target's "
                           "reference view, every decomposition candidate and the chosen one; for a mothership, per "
                           "drone the UAV paper's homographies against the reference object and the goal.");
  service.leaveSharedMemoryOut();  // small samples only (runtime/service.hpp)
  std::string vehicle;
  double reference_distance_m = 2.0;
  service.cli().add_option("--vehicle", vehicle, "Vehicle name (its id in the scenario)")->required();
  service.cli()
      .add_option("--reference-distance", reference_distance_m,
                  "d*: distance of a target's reference camera to the target plane (m)")
      ->check(runtime::finitePositive());
  UavHomographyNodeOptions uav;
  std::string write_goal;
  std::vector<std::string> goal_images;
  service.cli()
      .add_option("--goal", uav.goal_file,
                  "mothership: the goal (daisy-uav-goal/1 from --write-goal); default: rendered from the scenario")
      ->check(CLI::ExistingFile);
  service.cli().add_option("--write-goal", write_goal, "mothership: write the goal to this file and exit");
  service.cli()
      .add_option("--goal-image", goal_images,
                  "mothership, with --write-goal: the goal from these images (taken by the mothership's camera at "
                  "the reference pose, drones held at their desired poses; corners averaged) instead of the scenario")
      ->check(CLI::ExistingFile);
  if (auto exit_code = service.parse(argc, argv)) return *exit_code;
  if (service.scenario() == nullptr) {
    std::cerr << "daisy-homography: --scenario FILE is required (the site's targets)\n";
    return 2;
  }
  if (!write_goal.empty())
    return service.run([&](runtime::Service& s) { return writeGoal(s, vehicle, goal_images, write_goal); });
  if (localization::isMothership(*service.scenario(), vehicle)) {
    uav.vehicle = vehicle;
    return service.run([&](runtime::Service& s) { return runUavHomography(s, uav); });
  }
  services::homography::HomographyCoreOptions options;
  try {
    options = services::homography::coreOptionsFor(*service.scenario(), vehicle, reference_distance_m);
  } catch (const std::invalid_argument& e) {
    std::cerr << "daisy-homography: --vehicle: " << e.what() << "\n";
    return 2;
  }
  // The participant and the node outlive run(): its last heartbeat (state stopping) still reads the
  // node's reader counters (Service::watchReader keeps references to them).
  std::optional<transport::Participant> participant;
  std::optional<services::homography::HomographyNode> node;
  return service.run([&](runtime::Service& s) {
    services::homography::HomographyCore core(options, localization::siteTargets(*s.scenario()));
    // The site's cameras serve until their CameraInfo arrives (discovery takes a while after a restart).
    for (const auto& calibration : localization::siteCameras(*s.scenario(), vehicle)) core.setCamera(calibration);
    s.log().info("vehicle '{}' ({}, {}), d* = {} m, {} site targets", vehicle, options.vehicle_id,
                 options.ground_vehicle ? "ground" : "air", options.reference_distance_m,
                 s.scenario()->targets.size());
    participant.emplace(s.participantOptions());
    s.startHeartbeat(*participant);
    node.emplace(s, *participant, std::move(core));
    s.log().info("subscribed ({})", s.options().dds);
    s.health().setState(msg::ServiceState::kRunning);
    s.waitForStop();
    return 0;
  });
}
