// daisy-feature: detects targets in one camera's images and publishes them on daisy/features.
#include "feature/feature_node.hpp"
#include "runtime/service.hpp"

int main(int argc, char** argv) {
  daisy::runtime::Service service("feature", "Detects targets in one camera's images (daisy/features).");
  daisy::feature::FeatureOptions options;
  service.cli().add_option("--camera", options.camera, "camera name (its images: daisy/camera/<name>/image)")->required();
  service.nameInstanceBy(options.camera);
  service.cli()
      .add_option("--detector", options.detector, "apriltag, rectangle or auto (rectangles when the scenario has only those)")
      ->check(CLI::IsMember({"apriltag", "rectangle", "auto"}))
      ->capture_default_str();
  service.cli()
      .add_option("--decimate", options.decimate,
                  "AprilTags: search every image at 1/N of its size. Default 1: full size, and half size while "
                  "every tag in view is 60 px or more (2 always is about 3x faster but loses tags up to 30 px a side)")
      ->check(CLI::Range(1, 4))
      ->capture_default_str();
  if (auto exit_code = service.parse(argc, argv)) return *exit_code;
  return service.run([&](daisy::runtime::Service& s) { return daisy::feature::runFeature(s, options); });
}
