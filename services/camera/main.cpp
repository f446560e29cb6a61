// daisy-camera: publishes one camera's images and CameraInfo (synthetic, folder, video or device).
#include <cstdio>

#include "camera/camera_node.hpp"
#include "runtime/number_checks.hpp"
#include "runtime/service.hpp"

int main(int argc, char** argv) {
  daisy::runtime::Service service("camera", "Publishes one camera's images (daisy/camera/<name>/image) and CameraInfo.");
  daisy::camera::CameraOptions options;
  auto& cli = service.cli();
  cli.add_option("--camera", options.camera, "camera name in the scenario (its vehicle follows)")->required();
  service.nameInstanceBy(options.camera);
  cli.add_option("--source", options.source, "synthetic, folder:DIR, video:FILE or device:N")->capture_default_str();
  cli.add_option("--fps", options.fps, "frame rate of folder/video/device sources (default: folder 10, video its own)")
      ->check(daisy::runtime::finitePositive());
  cli.add_option("--on-end", options.on_end, "when the source ends or fails: exit or wait")
      ->check(CLI::IsMember({"exit", "wait"}))
      ->capture_default_str();
  cli.add_option("--encoding", options.encoding, "mono8, bgr8 or auto (bgr8 when every target is a rectangle)")
      ->check(CLI::IsMember({"mono8", "bgr8", "auto"}))
      ->capture_default_str();
  if (auto exit_code = service.parse(argc, argv)) return *exit_code;
  // Start-up problems end the process at once with one line and exit code 2.
  auto plan = daisy::camera::planCamera(service.scenario(), service.options().scenario_path, options);
  if (!plan.camera) {
    std::fprintf(stderr, "daisy-camera: %s\n", plan.problem.c_str());
    return 2;
  }
  return service.run([&](daisy::runtime::Service& s) {
    return daisy::camera::runCamera(s, options, *plan.camera, plan.encoding, std::move(plan.source));
  });
}
