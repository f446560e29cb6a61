#include "scenario/generator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "geometry/rotation.hpp"
#include "scenario/loader.hpp"
#include "scenario/truth.hpp"

namespace daisy::scenario {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr GeneratedKind kKinds[] = {GeneratedKind::kAisle, GeneratedKind::kLongAisle, GeneratedKind::kFleet,
                                    GeneratedKind::kMothership};

TEST(ScenarioGenerator, TheSameSeedGivesTheSameFileAndOtherSeedsOthers) {
  for (auto kind : kKinds) {
    EXPECT_EQ(generateScenarioJson(kind, 7), generateScenarioJson(kind, 7)) << toString(kind);
    EXPECT_NE(generateScenarioJson(kind, 7), generateScenarioJson(kind, 8)) << toString(kind);
  }
}

TEST(ScenarioGenerator, KindNamesRoundTrip) {
  for (auto kind : kKinds) EXPECT_EQ(generatedKindFromName(toString(kind)), kind);
  EXPECT_FALSE(generatedKindFromName("orchard"));
}

TEST(ScenarioGenerator, GroundLayoutsStayInTheirRanges) {
  std::set<double> sizes;
  int u_turns = 0, reversing = 0, gaps = 0, distorted = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const Scenario s = generateScenario(GeneratedKind::kAisle, seed);
    ASSERT_EQ(s.vehicles.size(), 1u);
    int surveyed = 0;
    for (const auto& t : s.targets) {
      EXPECT_GE(t.width_m, 0.15 - 1e-9);
      EXPECT_LE(t.width_m, 0.4 + 1e-9);
      sizes.insert(t.width_m);
      // Facing down, tilted at most 15 deg.
      const double tilt = std::acos(std::clamp(-t.T_G_T.linear().col(2).z(), -1.0, 1.0));
      EXPECT_LE(tilt, 15 * kDeg + 1e-6) << s.name << " " << t.id;
      EXPECT_GT(t.T_G_T.translation().z(), 1.2);
      EXPECT_LT(t.T_G_T.translation().z(), 3.9);
      surveyed += t.surveyed;
    }
    EXPECT_TRUE(s.targets.front().surveyed);
    gaps += surveyed > 1;
    const Vehicle& v = s.vehicles.front();
    ASSERT_EQ(v.cameras.size(), 2u);
    for (const auto& c : v.cameras) {
      distorted += c.intrinsics.hasDistortion();
      const double hfov = 2 * std::atan(0.5 * c.intrinsics.width_px / c.intrinsics.fx);
      EXPECT_GE(hfov, 60 * kDeg - 1e-3);
      EXPECT_LE(hfov, 100 * kDeg + 1e-3);
    }
    // Speeds between waypoints at most 1 m/s; a U-turn turns the heading by 180 deg.
    for (std::size_t i = 1; i < v.trajectory.size(); ++i) {
      const auto& a = v.trajectory[i - 1];
      const auto& b = v.trajectory[i];
      EXPECT_LE((b.position_G - a.position_G).norm() / (b.t_s - a.t_s), 1.0 + 1e-3) << s.name;
    }
    const double turned = std::abs(*v.trajectory.back().yaw_rad - *v.trajectory.front().yaw_rad);
    (turned > 3 ? u_turns : reversing) += 1;
  }
  EXPECT_GT(sizes.size(), 20u);
  EXPECT_GT(u_turns, 5);
  EXPECT_GT(reversing, 5);
  EXPECT_GT(gaps, 5);
  EXPECT_GT(distorted, 40);
}

TEST(ScenarioGenerator, EveryLayoutStartsWithASurveyedTagInView) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Scenario s = generateScenario(GeneratedKind::kAisle, seed);
    const Vehicle& v = s.vehicles.front();
    const auto seen = projectTarget(v.cameras.front().intrinsics, cameraPoseAt(v, v.cameras.front(), 0), s.targets.front());
    EXPECT_TRUE(seen.in_front && seen.facing && seen.inside_image) << s.name;
  }
}

TEST(ScenarioGenerator, FleetsAndMothershipsHaveTheirVehicles) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const Scenario fleet = generateScenario(GeneratedKind::kFleet, seed);
    EXPECT_EQ(fleet.vehicles.size(), 3u);
    std::set<int> codes;
    for (const auto& t : fleet.targets) EXPECT_TRUE(codes.insert(t.code).second) << fleet.name << " " << t.id;
    const Scenario mothership = generateScenario(GeneratedKind::kMothership, seed);
    ASSERT_GE(mothership.vehicles.size(), 3u);
    EXPECT_EQ(mothership.vehicles.front().cameras.size(), 1u);
    ASSERT_TRUE(mothership.reference_camera_pose);
    for (std::size_t i = 1; i < mothership.vehicles.size(); ++i) {
      EXPECT_TRUE(mothership.vehicles[i].commanded);
      ASSERT_TRUE(mothership.vehicles[i].desired_pose);
    }
  }
}

}  // namespace
}  // namespace daisy::scenario
