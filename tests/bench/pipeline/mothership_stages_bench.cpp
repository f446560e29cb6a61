// mothership_stages_bench: the mothership's stages in one process, no DDS: the baseline of the mothership
// row of the pipeline benchmark. The same cores the services run, fed as the nodes feed them, closing the
// loop as the services do: SimCore ticks -> mounted targets moved, SyntheticCamera::render +
// toImageMessage (camera) -> FeatureCore::process (feature) -> UavHomographyCore::onFeatures (homography)
// -> UavCore::onHomography per drone (fusion) -> servo::commandFor -> SimCore::command (sim).
// Prints one JSON object: per-stage p50/p99/mean in ms per image, and "total_ms", image to the last
// drone's command (every stage in sequence, as one core would).
//
//   mothership_stages_bench --scenario FILE [--duration-s S] [--vehicle NAME]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "camera/camera_core.hpp"
#include "feature/feature_core.hpp"
#include "runtime/localization_messages.hpp"
#include "fusion/uav_core.hpp"
#include "homography/uav_homography_core.hpp"
#include "homography/uav_homography_node.hpp"
#include "runtime/ids.hpp"
#include "scenario/loader.hpp"
#include "scenario/truth.hpp"
#include "servo/servo_core.hpp"
#include "sim/sim_core.hpp"
#include "stage_stats.hpp"

namespace {

using daisy::bench::Clock;
using daisy::bench::msSince;
using daisy::bench::stats;
int fail(const std::string& m) { return daisy::bench::fail("mothership_stages_bench", m); }

}  // namespace

int main(int argc, char** argv) {
  namespace homography = daisy::services::homography;
  namespace fusion = daisy::services::fusion;
  namespace servo = daisy::services::servo;
  std::string scenario_path, vehicle_name = "mothership";
  double duration_s = 20.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string arg = argv[i], value = argv[i + 1];
    if (arg == "--scenario") scenario_path = value;
    else if (arg == "--duration-s") duration_s = std::stod(value);
    else if (arg == "--vehicle") vehicle_name = value;
    else return fail("unknown option " + arg);
  }
  if (scenario_path.empty()) return fail("usage: mothership_stages_bench --scenario FILE [--duration-s S] [--vehicle NAME]");
  const auto loaded = daisy::scenario::loadScenario(scenario_path);
  if (!loaded.ok()) return fail(loaded.message());
  const daisy::scenario::Scenario& scenario = *loaded.scenario;
  try {
    homography::UavGoal goal = homography::loadOrRenderGoal(scenario, vehicle_name, "");
    const auto contents = homography::contentsOf(goal);
    const auto site = daisy::localization::uavSiteFrom(scenario, vehicle_name, &contents);
    if (!site.site) return fail(site.error);
    const homography::UavHomographyCore hom(*site.site, std::move(goal));
    fusion::UavCore fus(*site.site);
    std::map<std::uint64_t, Eigen::Vector3d> s_11;  // by drone
    for (const auto& t : scenario.targets)
      if (t.mounted()) s_11[daisy::runtime::stableId(t.mounted_on)] = daisy::scenario::targetCornersInTarget(t)[0];

    const std::int64_t epoch_ns = 1'000'000'000'000'000'000;
    daisy::sim::SimCore sim(scenario, epoch_ns);
    daisy::sim::TickSchedule schedule(scenario, duration_s);
    auto setup = daisy::camera::findCamera(scenario, site.site->camera_name);
    if (!setup) return fail("no camera " + site.site->camera_name);
    const auto encoding = daisy::camera::defaultEncoding(scenario);
    daisy::camera::SyntheticCamera camera(scenario, *setup, encoding);
    daisy::feature::FeatureCore feature(setup->camera_id, daisy::feature::defaultDetector(&scenario));
    feature.offerCameraInfo(daisy::runtime::toCalibration(daisy::camera::cameraInfoFrom(*setup, epoch_ns)));

    std::vector<double> render_ms, detect_ms, homography_ms, fusion_ms, servo_ms, total_ms;
    std::uint64_t sequence = 0;
    int tracked = 0, commands = 0;
    while (auto tick = schedule.next()) {
      const auto truths = sim.truthAt(*tick);
      for (const auto& truth : truths)
        if (const auto index = camera.mountedTargetOf(truth)) camera.moveTarget(*index, truth.T_G_E);
      for (const auto& truth : truths) {
        if (!camera.isOwnTruth(truth)) continue;
        auto t0 = Clock::now();
        auto frame = camera.render(truth);
        auto image = daisy::camera::toImageMessage(frame.image, encoding, *setup, truth.stamp_ns, ++sequence);
        const double r = msSince(t0);
        t0 = Clock::now();
        auto outcome = feature.process(image);
        const double d = msSince(t0);
        if (outcome.status != daisy::feature::InputStatus::kOk) continue;
        t0 = Clock::now();
        const auto samples = hom.onFeatures(daisy::runtime::toFrameObservations(outcome.features));
        const double h = msSince(t0);
        t0 = Clock::now();
        std::vector<daisy::msg::UavError> errors;
        for (const auto& sample : samples)
          for (const auto& e : fus.onHomography(sample).errors) errors.push_back(daisy::runtime::toMessage(e, fus.sourceId()));
        const double f = msSince(t0);
        t0 = Clock::now();
        const double t_s = static_cast<double>(tick->t_ns) * 1e-9;
        for (const auto& e : errors) {
          tracked += e.status == daisy::msg::UavStatus::kTracked;
          const auto c = servo::commandFor(e, s_11.at(e.uav_id), servo::ServoGains{}, 1);
          commands += sim.command(c, t_s);
        }
        const double s = msSince(t0);
        render_ms.push_back(r);
        detect_ms.push_back(d);
        homography_ms.push_back(h);
        fusion_ms.push_back(f);
        servo_ms.push_back(s);
        total_ms.push_back(r + d + h + f + s);
      }
    }
    nlohmann::json out{{"scenario", scenario.name}, {"vehicle", vehicle_name}, {"duration_s", duration_s},
                       {"images", render_ms.size()}, {"errors_tracked", tracked}, {"commands_applied", commands},
                       {"render_ms", stats(render_ms)}, {"detect_ms", stats(detect_ms)},
                       {"homography_ms", stats(homography_ms)}, {"fusion_ms", stats(fusion_ms)},
                       {"servo_ms", stats(servo_ms)}, {"total_ms", stats(total_ms)}};
    std::printf("%s\n", out.dump().c_str());
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  return 0;
}
