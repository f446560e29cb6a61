// daisy-fusion: localizes one vehicle from the targets its cameras see and daisy-chains new targets; for a
// mothership, the regulation errors of the drones it sees against their desired poses.
#include <map>
#include <string>

#include "fusion/fusion_node.hpp"
#include "runtime/number_checks.hpp"
#include "localization/uav_site.hpp"
#include "fusion/uav_node.hpp"
#include "runtime/service.hpp"

using namespace daisy::services::fusion;

int main(int argc, char** argv) {
  daisy::runtime::Service service(
      "fusion",
      "Localizes one vehicle (daisy/vehicle/pose) and daisy-chains its targets (daisy/map/targets); for a "
      "mothership, the regulation errors of its drones (daisy/uav/error).");
  service.leaveSharedMemoryOut();  // small samples only (runtime/service.hpp)
  FusionNodeOptions options;
  UavNodeOptions uav;
  auto& cli = service.cli();
  cli.add_option("--vehicle", options.vehicle, "vehicle name (in the scenario)")->required();
  cli.add_option("--estimator", options.estimator, "primary estimator: rig (daisy's) or seed (the greenhouse paper's)")
      ->check(CLI::IsMember({"rig", "seed"}))
      ->capture_default_str();
  cli.add_option("--map-file", options.map_file, "the vehicle's target map (JSON), loaded at start, written on change");
  cli.add_option("--reference-distance", options.reference_distance_m, "d* of the reference views (m)")
      ->check(daisy::runtime::finitePositive())
      ->capture_default_str();
  cli.add_option("--wait-ms", options.wait_ms, "longest wait for an instant's pieces (ms)")
      ->check(daisy::runtime::finiteRange(0.0, 1000.0))
      ->capture_default_str();
  cli.add_option("--max-position-sigma", options.max_position_sigma_m,
                 "a pose whose own position sigma exceeds it is not published (m)")
      ->check(daisy::runtime::finitePositive())
      ->capture_default_str();
  cli.add_option("--map-publish-hz", options.map_publish_hz,
                 "most map samples per target and second (without --map-file)")
      ->check(daisy::runtime::finitePositive())
      ->capture_default_str();
  cli.add_option("--map-save-hz", options.map_save_hz,
                 "most map file writes per second; with --map-file a record goes out once it is written")
      ->check(daisy::runtime::finitePositive())
      ->capture_default_str();
  cli.add_option("--loop-closure", options.loop_closure,
                 "optimise the pose graph of keyframes and targets when the chain closes a loop (on or off)")
      ->transform(CLI::CheckedTransformer(std::map<std::string, bool>{{"on", true}, {"off", false}}))
      ->capture_default_str();
  cli.add_option("--max-sigma", uav.max_sigma, "mothership: a drone whose errors' sigma exceeds it is ambiguous")
      ->check(daisy::runtime::finitePositive())
      ->capture_default_str();
  cli.add_flag("--free-tilt", uav.free_tilt,
               "mothership: estimate each drone's tilt from its image instead of taking it level (the paper's assumption)");
  if (auto exit_code = service.parse(argc, argv)) return *exit_code;
  return service.run([&](daisy::runtime::Service& s) {
    if (daisy::localization::isMothership(s.requireScenario(), options.vehicle)) {
      uav.vehicle = options.vehicle;
      return runUavFusion(s, uav);
    }
    return runFusion(s, options);
  });
}
