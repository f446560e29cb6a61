// The shipped greenhouse scenarios make the accuracy goals reachable: every camera frame is computed
// from the scenario's truth (no images), counting the targets a detector can find (all four corners
// inside the image with a quiet zone of one tag cell, at least kMinSidePx on the shortest side).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include "scenario/loader.hpp"
#include "scenario/truth.hpp"

namespace daisy::scenario {
namespace {

constexpr double kMinSidePx = 30.0;

Scenario load(const std::string& name) {
  const ScenarioLoadResult result = loadScenario(std::string(DAISY_SCENARIO_DIR) + "/" + name);
  EXPECT_TRUE(result.ok()) << result.message();
  return result.ok() ? *result.scenario : Scenario{};
}

/// True when a detector can find the target: in front, facing, every corner at least one tag cell
/// (side / 8) inside the image.
bool detectable(const TargetInImage& seen, const geometry::CameraModel& camera) {
  if (!seen.in_front || !seen.facing || !seen.inside_image || seen.min_side_px < kMinSidePx) return false;
  const double margin = seen.min_side_px / 8.0;
  return std::all_of(seen.corners_px.begin(), seen.corners_px.end(), [&](const Eigen::Vector2d& p) {
    return p.x() >= margin && p.y() >= margin && p.x() <= camera.width_px - 1 - margin &&
           p.y() <= camera.height_px - 1 - margin;
  });
}

struct Visibility {
  /// Per target id: camera frames in which it is detectable.
  std::map<std::string, int> sightings;
  /// Per camera id: frames, frames with no target, most targets in one frame.
  std::map<std::string, int> frames, empty_frames, most;
  /// Per vehicle: instants at which the surveyed target and an unknown one are both seen (any cameras).
  std::map<std::string, int> surveyed_with_unknown;
};

Visibility visibility(const Scenario& scenario, double rate_hz, double duration_s) {
  Visibility out;
  std::set<std::string> surveyed;
  for (const Target& target : scenario.targets)
    if (target.surveyed) surveyed.insert(target.id);
  const int frames = static_cast<int>(std::floor(duration_s * rate_hz));
  for (int k = 0; k <= frames; ++k) {
    const Truth truth = truthAt(scenario, k / rate_hz);
    for (std::size_t v = 0; v < truth.vehicles.size(); ++v) {
      bool saw_surveyed = false, saw_unknown = false;
      for (std::size_t c = 0; c < truth.vehicles[v].cameras.size(); ++c) {
        const Camera& camera = scenario.vehicles[v].cameras[c];
        int count = 0;
        for (const TargetInImage& seen : truth.vehicles[v].cameras[c].targets) {
          if (!detectable(seen, camera.intrinsics)) continue;
          ++count;
          ++out.sightings[seen.target_id];
          (surveyed.count(seen.target_id) ? saw_surveyed : saw_unknown) = true;
        }
        ++out.frames[camera.id];
        if (count == 0) ++out.empty_frames[camera.id];
        out.most[camera.id] = std::max(out.most[camera.id], count);
      }
      if (saw_surveyed && saw_unknown) ++out.surveyed_with_unknown[scenario.vehicles[v].id];
    }
  }
  return out;
}

double duration(const Scenario& scenario) {
  double end = 0;
  for (const Vehicle& vehicle : scenario.vehicles) end = std::max(end, vehicle.trajectory.back().t_s);
  return end;
}

TEST(ShippedScenarios, GreenhouseAisleHasOneSurveyedAndTwelveUnknownTagsOverFifteenMetres) {
  const Scenario scenario = load("greenhouse-aisle.json");
  ASSERT_EQ(scenario.vehicles.size(), 1u);
  ASSERT_EQ(scenario.vehicles[0].cameras.size(), 2u);
  int surveyed = 0, unknown = 0;
  double x_min = 1e9, x_max = -1e9;
  std::set<int> codes;
  for (const Target& target : scenario.targets) {
    EXPECT_EQ(target.family, TargetFamily::kAprilTag36h11);
    codes.insert(target.code);
    (target.surveyed ? surveyed : unknown) += 1;
    x_min = std::min(x_min, target.T_G_T.translation().x());
    x_max = std::max(x_max, target.T_G_T.translation().x());
  }
  EXPECT_EQ(surveyed, 1);
  EXPECT_GE(unknown, 12);
  EXPECT_EQ(codes.size(), scenario.targets.size()) << "codes must be distinct";
  EXPECT_GE(x_max - x_min, 14.5);
  // A colour camera's images, as hard as the real photographs (vision_realism_test).
  EXPECT_EQ(scenario.noise.effects.demosaicing, CameraEffects::Demosaicing::kBilinear);
  EXPECT_GT(scenario.noise.effects.jpeg_quality, 0);
  EXPECT_GT(scenario.noise.effects.full_well_electrons, 0);
  for (const Camera& camera : scenario.vehicles[0].cameras) EXPECT_DOUBLE_EQ(camera.rate_hz, 30.0);
  // There and back: the vehicle ends where it started, after about a minute.
  const auto& trajectory = scenario.vehicles[0].trajectory;
  EXPECT_LT((trajectory.front().position_G - trajectory.back().position_G).norm(), 1e-9);
  EXPECT_GT(duration(scenario), 55.0);
  EXPECT_LT(duration(scenario), 75.0);
}

TEST(ShippedScenarios, GreenhouseAisleCamerasSeeOneToThreeTagsAndEveryUnknownTagOften) {
  const Scenario scenario = load("greenhouse-aisle.json");
  Visibility seen = visibility(scenario, 30.0, duration(scenario));
  for (const Target& target : scenario.targets)
    EXPECT_GE(seen.sightings[target.id], 100) << target.id << " is seen too rarely";
  for (const auto& [camera, most] : seen.most) {
    EXPECT_LE(most, 3) << camera;
    EXPECT_GE(most, 2) << camera;
    // A camera sees nothing only while the vehicle is at an aisle end looking out of it.
    EXPECT_LT(seen.empty_frames.at(camera), seen.frames.at(camera) / 5) << camera;
  }
  EXPECT_GE(seen.surveyed_with_unknown.at("wmr1"), 30) << "surveyed and next tag seen together";
}

TEST(ShippedScenarios, GreenhouseFleetRunsThreeRobotsInTwoAislesEachWithASurveyedStart) {
  const Scenario scenario = load("greenhouse-fleet.json");
  ASSERT_EQ(scenario.vehicles.size(), 3u);
  std::set<double> aisles_y;
  for (const Vehicle& vehicle : scenario.vehicles) {
    aisles_y.insert(std::round(vehicle.trajectory.front().position_G.y()));
    for (const Camera& camera : vehicle.cameras) EXPECT_DOUBLE_EQ(camera.rate_hz, 10.0);
  }
  EXPECT_EQ(aisles_y.size(), 2u);
  std::set<int> codes;
  for (const Target& target : scenario.targets) codes.insert(target.code);
  EXPECT_EQ(codes.size(), scenario.targets.size());
  Visibility seen = visibility(scenario, 10.0, duration(scenario));
  for (const Target& target : scenario.targets)
    EXPECT_GE(seen.sightings[target.id], 20) << target.id << " is seen too rarely";
  for (const Vehicle& vehicle : scenario.vehicles)
    EXPECT_GE(seen.surveyed_with_unknown[vehicle.id], 5) << vehicle.id;
}

}  // namespace
}  // namespace daisy::scenario
