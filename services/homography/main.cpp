// daisy-homography: per frame of one vehicle's cameras and per site target seen, the greenhouse
// paper's homographies against the target's reference view (topic daisy/homography).
#include <cmath>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>

#include "homography/homography_core.hpp"
#include "homography/homography_node.hpp"
#include "runtime/service.hpp"

int main(int argc, char** argv) {
  using namespace daisy;
  runtime::Service service("homography",
                           "Homographies of every target seen by one vehicle's cameras against the target's "
                           "reference view, every decomposition candidate and the chosen one.");
  std::string vehicle;
  double reference_distance_m = 2.0;
  service.cli().add_option("--vehicle", vehicle, "Vehicle name (its id in the scenario)")->required();
  service.cli()
      .add_option("--reference-distance", reference_distance_m,
                  "d*: distance of a target's reference camera to the target plane (m)")
      ->check(CLI::Validator(
          [](std::string& value) {
            double d = 0;
            try {
              d = std::stod(value);
            } catch (const std::exception&) {
            }
            return d > 0 && std::isfinite(d) ? std::string()
                                             : "must be a distance in metres > 0, not '" + value + "'";
          },
          "METRES > 0"));
  if (auto exit_code = service.parse(argc, argv)) return *exit_code;
  if (service.scenario() == nullptr) {
    std::cerr << "daisy-homography: --scenario FILE is required (the site's targets)\n";
    return 2;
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
    services::homography::HomographyCore core(options, services::homography::siteTargets(*s.scenario()));
    // The site's cameras serve until their CameraInfo arrives (discovery takes a while after a restart).
    for (const auto& info : services::homography::siteCameras(*s.scenario(), vehicle)) core.setCamera(info);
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
