// daisy-fusion: localizes one vehicle from the targets its cameras see and daisy-chains new targets; for a
// mothership, the regulation errors of the drones it sees against their desired poses.
#include <opencv2/imgcodecs.hpp>

#include "fusion/fusion_node.hpp"
#include "fusion/uav_core.hpp"
#include "fusion/uav_node.hpp"
#include "runtime/service.hpp"

namespace {

using namespace daisy::services::fusion;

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
  const UavSiteResult site = uavSiteFrom(scenario, vehicle, goal);
  if (!site.site) throw std::runtime_error("goal: " + site.error);
  if (const std::string error = saveGoalFile(goal, out); !error.empty()) throw std::runtime_error(error);
  service.log().info("goal with {} targets written to {} ({})", goal.targets.size(), out, goal.source);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  daisy::runtime::Service service(
      "fusion",
      "Localizes one vehicle (daisy/vehicle/pose) and daisy-chains its targets (daisy/map/targets); for a "
      "mothership, the regulation errors of its drones (daisy/uav/error).");
  FusionNodeOptions options;
  UavNodeOptions uav;
  std::string write_goal;
  std::vector<std::string> goal_images;
  auto& cli = service.cli();
  cli.add_option("--vehicle", options.vehicle, "vehicle name (in the scenario)")->required();
  cli.add_option("--estimator", options.estimator, "primary estimator: rig (daisy's) or seed (the greenhouse paper's)")
      ->check(CLI::IsMember({"rig", "seed"}))
      ->capture_default_str();
  cli.add_option("--map-file", options.map_file, "the vehicle's target map (JSON), loaded at start, written on change");
  cli.add_option("--reference-distance", options.reference_distance_m, "d* of the reference views (m)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cli.add_option("--wait-ms", options.wait_ms, "longest wait for an instant's pieces (ms)")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  cli.add_option("--map-publish-hz", options.map_publish_hz, "most map samples per target and second")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cli.add_option("--goal", uav.goal_file,
                 "mothership: the goal (daisy-uav-goal/1 from --write-goal); default: rendered from the scenario")
      ->check(CLI::ExistingFile);
  cli.add_option("--max-sigma", uav.max_sigma, "mothership: a drone whose errors' sigma exceeds it is ambiguous")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cli.add_flag("--free-tilt", uav.free_tilt,
               "mothership: estimate each drone's tilt from its image instead of taking it level (the paper's assumption)");
  cli.add_option("--write-goal", write_goal, "mothership: write the goal to this file and exit");
  cli.add_option("--goal-image", goal_images,
                 "mothership, with --write-goal: the goal from these images (taken by the mothership's camera at the "
                 "reference pose, drones held at their desired poses; corners averaged) instead of the scenario")
      ->check(CLI::ExistingFile);
  if (auto exit_code = service.parse(argc, argv)) return *exit_code;
  return service.run([&](daisy::runtime::Service& s) {
    if (!write_goal.empty()) return writeGoal(s, options.vehicle, goal_images, write_goal);
    if (isMothership(s.requireScenario(), options.vehicle)) {
      uav.vehicle = options.vehicle;
      return runUavFusion(s, uav);
    }
    return runFusion(s, options);
  });
}
