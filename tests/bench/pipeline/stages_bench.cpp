// pipeline_stages_bench: the pipeline's stages in one process, no DDS: the baseline of the pipeline
// benchmark. The same cores the services run, fed the same way the nodes feed them: SimCore ticks ->
// SyntheticCamera::render + toImageMessage (camera) -> FeatureCore::process (feature) ->
// HomographyCore::processFrame (homography) -> FusionCore::onFeatures/onHomography + flush (fusion),
// the fusion's changed map targets fed back to the homography core as the map topic would.
// Prints one JSON object: per-stage p50/p99/mean in ms per frame (camera stages) or per instant
// (fusion), "total_ms": the critical path of an instant when the cameras run in parallel processes
// (slowest camera's render + detect + homography, then fusion), "sequential_ms": all of it on one core.
//
//   pipeline_stages_bench --scenario FILE [--duration-s S] [--vehicle NAME]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "camera/camera_core.hpp"
#include "feature/feature_core.hpp"
#include "fusion/fusion_core.hpp"
#include "homography/homography_core.hpp"
#include "localization/site.hpp"
#include "runtime/ids.hpp"
#include "runtime/localization_messages.hpp"
#include "scenario/loader.hpp"
#include "sim/sim_core.hpp"
#include "stage_stats.hpp"

namespace {

using daisy::bench::Clock;
using daisy::bench::msSince;
using daisy::bench::stats;
int fail(const std::string& m) { return daisy::bench::fail("pipeline_stages_bench", m); }

}  // namespace

int main(int argc, char** argv) {
  namespace fusion = daisy::services::fusion;
  namespace homography = daisy::services::homography;
  std::string scenario_path, vehicle_name;
  double duration_s = 20.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string arg = argv[i], value = argv[i + 1];
    if (arg == "--scenario") scenario_path = value;
    else if (arg == "--duration-s") duration_s = std::stod(value);
    else if (arg == "--vehicle") vehicle_name = value;
    else return fail("unknown option " + arg);
  }
  if (scenario_path.empty()) return fail("usage: pipeline_stages_bench --scenario FILE [--duration-s S] [--vehicle NAME]");
  const auto loaded = daisy::scenario::loadScenario(scenario_path);
  if (!loaded.ok()) return fail(loaded.message());
  const daisy::scenario::Scenario& scenario = *loaded.scenario;
  if (vehicle_name.empty()) vehicle_name = scenario.vehicles.front().id;

  const std::int64_t epoch_ns = 1'000'000'000'000'000'000;
  daisy::sim::SimCore sim(scenario, epoch_ns);
  daisy::sim::TickSchedule schedule(scenario, duration_s);

  struct CameraStages {
    daisy::camera::CameraSetup setup;
    std::unique_ptr<daisy::camera::SyntheticCamera> camera;
    std::unique_ptr<daisy::feature::FeatureCore> feature;
    std::uint64_t sequence = 0;
  };
  std::map<std::uint64_t, CameraStages> cameras;  // by camera id
  const auto encoding = daisy::camera::defaultEncoding(scenario);
  const auto detector = daisy::feature::defaultDetector(&scenario);
  homography::HomographyCore hom(homography::coreOptionsFor(scenario, vehicle_name, 2.0),
                                 daisy::localization::siteTargets(scenario));
  fusion::FusionCore fus(fusion::fusionOptionsFor(scenario, vehicle_name, fusion::Estimator::kRig),
                         daisy::localization::siteTargets(scenario));
  for (const auto& vehicle : scenario.vehicles) {
    if (vehicle.id != vehicle_name) continue;
    for (const auto& c : vehicle.cameras) {
      auto setup = daisy::camera::findCamera(scenario, c.id);
      if (!setup) return fail("no camera " + c.id);
      CameraStages stages;
      stages.setup = *setup;
      stages.camera = std::make_unique<daisy::camera::SyntheticCamera>(scenario, *setup, encoding);
      stages.feature = std::make_unique<daisy::feature::FeatureCore>(setup->camera_id, detector);
      const auto info = daisy::camera::cameraInfoFrom(*setup, epoch_ns);
      const auto calibration = daisy::runtime::toCalibration(info);
      stages.feature->offerCameraInfo(calibration);
      hom.setCamera(calibration);
      fus.onCameraInfo(calibration);
      cameras.emplace(setup->camera_id, std::move(stages));
    }
  }
  if (cameras.empty()) return fail("vehicle " + vehicle_name + " has no cameras");

  std::vector<double> render_ms, detect_ms, homography_ms, fusion_ms, total_ms, sequential_ms;
  int instants = 0, poses = 0, features_with_targets = 0;
  while (auto tick = schedule.next()) {
    const auto truths = sim.truthAt(*tick);
    double slowest_camera = 0, sum_cameras = 0;
    bool any = false;
    for (const auto& truth : truths) {
      if (truth.kind != daisy::msg::EntityKind::kCamera) continue;
      auto it = cameras.find(truth.entity_id);
      if (it == cameras.end()) continue;
      CameraStages& c = it->second;
      auto t0 = Clock::now();
      auto frame = c.camera->render(truth);
      auto image = daisy::camera::toImageMessage(frame.image, encoding, c.setup, truth.stamp_ns, ++c.sequence);
      const double r = msSince(t0);
      t0 = Clock::now();
      auto outcome = c.feature->process(image);
      const double d = msSince(t0);
      if (outcome.status != daisy::feature::InputStatus::kOk) continue;
      features_with_targets += !outcome.features.targets.empty();
      t0 = Clock::now();
      // As the nodes do: the homography node converts the features and its estimates (which go out as
      // messages); the fusion node converts what it receives.
      auto result = hom.processFrame(daisy::runtime::toFrameObservations(outcome.features));
      std::vector<daisy::msg::HomographyEstimate> published;
      for (const auto& e : result.estimates) published.push_back(daisy::runtime::toMessage(e));
      const double h = msSince(t0);
      t0 = Clock::now();
      const std::int64_t now = truth.stamp_ns;
      fus.onFeatures(daisy::runtime::toFrameObservations(outcome.features), now);
      for (const auto& e : published) fus.onHomography(daisy::runtime::toStampedHomography(e), now);
      const double f_in = msSince(t0);
      render_ms.push_back(r);
      detect_ms.push_back(d);
      homography_ms.push_back(h);
      slowest_camera = std::max(slowest_camera, r + d + h);
      sum_cameras += r + d + h + f_in;
      any = true;
    }
    if (!any) continue;
    auto t0 = Clock::now();
    auto results = fus.flush();
    std::vector<daisy::msg::TargetEstimate> changed;
    for (const auto& res : results) {
      poses += !res.poses.empty();
      for (auto id : res.changed_targets) {
        const auto* entry = fus.map().find(id);
        if (entry && entry->status != daisy::mapping::TargetStatus::kUnknown)
          changed.push_back(daisy::runtime::toMessage(*entry, fus.options().source_id, tick->t_ns + epoch_ns));
      }
    }
    const double f = msSince(t0);
    for (const auto& e : changed) hom.setTarget(e.target_id, daisy::runtime::toExternalEstimate(e));
    ++instants;
    fusion_ms.push_back(f);
    total_ms.push_back(slowest_camera + f);
    sequential_ms.push_back(sum_cameras + f);
  }
  nlohmann::json out{{"scenario", scenario.name}, {"vehicle", vehicle_name}, {"duration_s", duration_s},
                     {"frames", render_ms.size()}, {"frames_with_targets", features_with_targets},
                     {"instants", instants}, {"instants_with_pose", poses},
                     {"render_ms", stats(render_ms)}, {"detect_ms", stats(detect_ms)},
                     {"homography_ms", stats(homography_ms)}, {"fusion_ms", stats(fusion_ms)},
                     {"total_ms", stats(total_ms)}, {"sequential_ms", stats(sequential_ms)}};
  std::printf("%s\n", out.dump().c_str());
  return 0;
}
