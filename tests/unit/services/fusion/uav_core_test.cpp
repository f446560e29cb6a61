// The mothership's homography and fusion cores together against the true geometry: exact corners give the
// errors of the UAV paper's definitions (eqs. (38)-(41)) to 1e-6 and homographies that carry the corners
// exactly, with a free decomposition candidate on the known normal; a drone out of view is lost.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "fusion/uav_core.hpp"
#include "fusion_test_support.hpp"
#include "geometry/uav_regulation.hpp"
#include "homography/uav_homography_core.hpp"
#include "uav_test_support.hpp"

namespace daisy::services::fusion {
namespace {

using geometry::Pose;
using homography::UavGoal;
using homography::UavHomographyCore;
using localization::UavSiteResult;

/// The mothership's site, with the goal the homography service has (or none, as the fusion service).
UavSiteResult uavSiteFrom(const scenario::Scenario& scenario, const std::string& vehicle, const UavGoal* goal) {
  if (!goal) return localization::uavSiteFrom(scenario, vehicle, nullptr);
  const localization::GoalContents contents = homography::contentsOf(*goal);
  return localization::uavSiteFrom(scenario, vehicle, &contents);
}
using testing::MothershipSite;
using testing::observe;

/// Features through the homography core, each drone's sample through the fusion core.
UavOutcome process(const UavHomographyCore& homographies, UavCore& fusion, const msg::FrameFeatures& f,
                   std::vector<msg::UavHomography>* samples = nullptr) {
  UavOutcome out;
  const auto hs = homographies.onFeatures(f);
  for (const auto& h : hs) {
    UavOutcome one = fusion.onHomography(h);
    out.errors.insert(out.errors.end(), one.errors.begin(), one.errors.end());
    out.poses.insert(out.poses.end(), one.poses.begin(), one.poses.end());
  }
  if (samples != nullptr) *samples = hs;
  return out;
}

/// RMS of p_b - G p_a (px).
double transferErrorPx(const std::array<double, 9>& G_rm, const msg::TargetObservation& a, const msg::TargetObservation& b) {
  Eigen::Matrix3d G;
  for (int i = 0; i < 9; ++i) G(i / 3, i % 3) = G_rm[static_cast<std::size_t>(i)];
  double sum2 = 0;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d pa(a.corners_px[2 * k], a.corners_px[2 * k + 1]), pb(b.corners_px[2 * k], b.corners_px[2 * k + 1]);
    sum2 += ((G * pa.homogeneous()).hnormalized() - pb).squaredNorm();
  }
  return std::sqrt(sum2 / 4);
}

TEST(UavCore, ExactCornersGiveThePapersErrorsOfTheTrueGeometry) {
  const MothershipSite s;
  const UavGoal goal = s.goal();
  const UavSiteResult site = uavSiteFrom(s.site, "mothership", &goal);
  ASSERT_TRUE(site.site) << site.error;
  const UavHomographyCore homographies(*site.site, goal);
  for (bool level : {true, false}) {
    UavOptions options;
    options.covariance = false;
    options.level = level;
    UavCore core(*site.site, options);
    std::mt19937 rng(7);
    for (int trial = 0; trial < 50; ++trial) {
      std::vector<Pose> T_G_V;
      const msg::FrameFeatures f = s.randomFrame(40.0 * (trial + 0.5) / 50, 1'000'000'000 + trial, rng, T_G_V);
      std::vector<msg::UavHomography> samples;
      const UavOutcome out = process(homographies, core, f, &samples);
      ASSERT_EQ(out.errors.size(), 3u);
      ASSERT_EQ(samples.size(), 3u);
      for (std::size_t i = 0; i < 3; ++i) {
        // The homographies carry the corners (eqs. (32)-(33)), and one free candidate is the known normal's.
        const msg::UavHomography& h = samples[i];
        EXPECT_LT(transferErrorPx(h.G.G, h.reference, h.drone), 1e-6);
        EXPECT_LT(transferErrorPx(h.G_rd.G, h.reference_apriori, h.desired), 1e-6);
        EXPECT_LT(transferErrorPx(h.G_r.G, h.reference, h.reference_apriori), 1e-6);
        for (const msg::UavPlaneHomography* plane : {&h.G, &h.G_rd, &h.G_r}) {
          ASSERT_GE(plane->chosen_index, 0);
          ASSERT_LT(static_cast<std::size_t>(plane->chosen_index), plane->candidates.size());
          const auto& chosen = plane->candidates[static_cast<std::size_t>(plane->chosen_index)];
          EXPECT_GT(Eigen::Vector3d(chosen.n.data()).dot(Eigen::Vector3d(plane->known_normal.n.data())), 0.999);
          EXPECT_LT(plane->known_normal.reprojection_error_px, 1e-6);
        }
        const msg::UavError& e = out.errors[i];
        ASSERT_EQ(e.status, msg::UavStatus::kTracked) << e.detail;
        const auto truth = s.trueErrors(i, T_G_V[i]);
        EXPECT_LT((Eigen::Vector3d(e.e_v.data()) - truth.e_v).norm(), 1e-6) << "trial " << trial << " drone " << i;
        EXPECT_LT((Eigen::Vector3d(e.e_omega.data()) - truth.e_w).norm(), 1e-6) << "trial " << trial << " drone " << i;
      }
      // Each drone's pose in G, from the reference object's, and the mothership's once.
      EXPECT_EQ(out.poses.size(), 4u);
      for (const msg::VehiclePose& p : out.poses) {
        for (std::size_t i = 0; i < 3; ++i) {
          if (p.vehicle_id != runtime::stableId(s.drone(i).id)) continue;
          EXPECT_LT((Eigen::Vector3d(p.T_G_V.position_m.data()) - T_G_V[i].translation()).norm(), 1e-6);
        }
      }
    }
  }
}

TEST(UavCore, ADroneOutOfViewIsLostAndTheOthersAreTracked) {
  const MothershipSite s;
  const UavGoal goal = s.goal();
  const UavHomographyCore homographies(*uavSiteFrom(s.site, "mothership", &goal).site, goal);
  UavCore core(*uavSiteFrom(s.site, "mothership", nullptr).site);
  const Pose T_G_C = scenario::cameraPoseAt(s.mothership(), s.camera(), 0);
  msg::FrameFeatures f;
  f.camera_id = runtime::stableId(s.camera().id);
  f.stamp_ns = 5;
  f.targets.push_back(observe(s.reference(), s.reference().T_G_T, s.camera().intrinsics, T_G_C, 0.05));
  f.targets.push_back(observe(s.droneTarget(1), *s.drone(1).desired_pose * s.droneTarget(1).T_V_T, s.camera().intrinsics,
                              T_G_C, 0.05));
  const UavOutcome out = process(homographies, core, f);
  ASSERT_EQ(out.errors.size(), 3u);
  EXPECT_EQ(out.errors[0].status, msg::UavStatus::kLost);
  EXPECT_EQ(out.errors[1].status, msg::UavStatus::kTracked) << out.errors[1].detail;
  EXPECT_LT(Eigen::Vector3d(out.errors[1].e_v.data()).norm(), 1e-6);  // at its desired pose
  EXPECT_EQ(out.errors[2].status, msg::UavStatus::kLost);
  // Without the reference object nobody is tracked.
  f.targets.erase(f.targets.begin());
  f.stamp_ns = 6;
  const UavOutcome without = process(homographies, core, f);
  ASSERT_EQ(without.errors.size(), 3u);
  for (const auto& e : without.errors) EXPECT_EQ(e.status, msg::UavStatus::kLost);
  EXPECT_TRUE(without.poses.empty());
}

TEST(UavCore, ADroneThatCannotBeSolvedOrIsTooUncertainIsAmbiguousAndHasNoPose) {
  const MothershipSite s;
  const UavGoal goal = s.goal();
  const UavHomographyCore homographies(*uavSiteFrom(s.site, "mothership", &goal).site, goal);
  std::mt19937 rng(5);
  std::vector<Pose> T_G_V;
  msg::FrameFeatures f = s.randomFrame(3.0, 10, rng, T_G_V);
  // Drone 1's corners on one line: its G cannot be estimated.
  auto& c = f.targets[1].corners_px;
  for (int k = 0; k < 4; ++k) c[2 * k + 1] = c[1] + 0.5 * (c[2 * k] - c[0]);
  UavCore core(*uavSiteFrom(s.site, "mothership", nullptr).site);
  const auto samples = homographies.onFeatures(f);
  ASSERT_EQ(samples.size(), 3u);
  EXPECT_EQ(samples[0].status, msg::UavStatus::kAmbiguous);
  EXPECT_NE(samples[0].detail.find("G"), std::string::npos) << samples[0].detail;
  UavOutcome out;
  for (const auto& h : samples) {
    const UavOutcome one = core.onHomography(h);
    out.errors.insert(out.errors.end(), one.errors.begin(), one.errors.end());
    out.poses.insert(out.poses.end(), one.poses.begin(), one.poses.end());
  }
  ASSERT_EQ(out.errors.size(), 3u);
  EXPECT_EQ(out.errors[0].status, msg::UavStatus::kAmbiguous);
  EXPECT_EQ(out.errors[1].status, msg::UavStatus::kTracked) << out.errors[1].detail;
  for (const auto& p : out.poses) EXPECT_NE(p.vehicle_id, runtime::stableId(s.drone(0).id));
  // Errors whose uncertainty exceeds max_sigma: ambiguous, not steered by.
  UavOptions strict;
  strict.max_sigma = 1e-9;
  UavCore doubtful(*uavSiteFrom(s.site, "mothership", nullptr).site, strict);
  const UavOutcome uncertain = doubtful.onHomography(samples[1]);
  ASSERT_EQ(uncertain.errors.size(), 1u);
  EXPECT_EQ(uncertain.errors[0].status, msg::UavStatus::kAmbiguous);
  EXPECT_NE(uncertain.errors[0].detail.find("uncertainty"), std::string::npos) << uncertain.errors[0].detail;
  for (const auto& p : uncertain.poses) EXPECT_NE(p.vehicle_id, runtime::stableId(s.drone(1).id));
}

TEST(UavCore, ASiteWithoutADronesDesiredPoseOrWithOtherIntrinsicsIsRefused) {
  const MothershipSite s;
  UavGoal goal = s.goal();
  goal.targets.pop_back();
  const UavSiteResult missing = uavSiteFrom(s.site, "mothership", &goal);
  EXPECT_FALSE(missing.site);
  EXPECT_NE(missing.error.find("uav3-tag"), std::string::npos) << missing.error;
  goal = s.goal();
  goal.camera.fx *= 1.01;
  EXPECT_FALSE(uavSiteFrom(s.site, "mothership", &goal).site);
  EXPECT_TRUE(uavSiteFrom(s.site, "mothership", nullptr).site);  // the fusion's site needs no goal
}

}  // namespace
}  // namespace daisy::services::fusion
