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
#include "runtime/localization_messages.hpp"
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
UavOutcome process(const UavHomographyCore& homographies, UavCore& fusion, const localization::FrameObservations& f,
                   std::vector<localization::UavHomographySample>* samples = nullptr) {
  UavOutcome out;
  const auto hs = homographies.onFeatures(f);
  for (const auto& h : hs) {
    UavOutcome one = fusion.onHomography(h);
    out.errors.insert(out.errors.end(), one.errors.begin(), one.errors.end());
    out.poses.insert(out.poses.end(), one.poses.begin(), one.poses.end());
    out.counters.insert(out.counters.end(), one.counters.begin(), one.counters.end());
  }
  if (samples != nullptr) *samples = hs;
  return out;
}

/// RMS of p_b - G p_a (px).
double transferErrorPx(const Eigen::Matrix3d& G, const localization::TargetView& a, const localization::TargetView& b) {
  double sum2 = 0;
  for (std::size_t k = 0; k < 4; ++k)
    sum2 += ((G * a.corners_px[k].homogeneous()).hnormalized() - b.corners_px[k]).squaredNorm();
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
    std::mt19937 rng(7);
    for (int trial = 0; trial < 50; ++trial) {
      // Each frame on its own: a core whose mothership track starts at it.
      UavCore core(*site.site, options);
      std::vector<Pose> T_G_V;
      const localization::FrameObservations f = s.randomFrame(40.0 * (trial + 0.5) / 50, 1'000'000'000 + trial, rng, T_G_V);
      std::vector<localization::UavHomographySample> samples;
      const UavOutcome out = process(homographies, core, f, &samples);
      ASSERT_EQ(out.errors.size(), 3u);
      ASSERT_EQ(samples.size(), 3u);
      for (std::size_t i = 0; i < 3; ++i) {
        // The homographies carry the corners (eqs. (32)-(33)), and one free candidate is the known normal's.
        const localization::UavHomographySample& h = samples[i];
        ASSERT_TRUE(h.drone && h.reference);
        EXPECT_LT(transferErrorPx(h.G.G, *h.reference, *h.drone), 1e-6);
        EXPECT_LT(transferErrorPx(h.G_rd.G, h.reference_apriori, h.desired), 1e-6);
        EXPECT_LT(transferErrorPx(h.G_r.G, *h.reference, h.reference_apriori), 1e-6);
        for (const localization::UavPlaneHomography* plane : {&h.G, &h.G_rd, &h.G_r}) {
          ASSERT_GE(plane->chosen_index, 0);
          ASSERT_LT(static_cast<std::size_t>(plane->chosen_index), plane->candidates.size());
          const auto& chosen = plane->candidates[static_cast<std::size_t>(plane->chosen_index)];
          EXPECT_GT(chosen.n.dot(plane->known_normal.n), 0.999);
          EXPECT_LT(plane->known_normal.reprojection_error_px, 1e-6);
        }
        const localization::UavErrorEstimate& e = out.errors[i];
        ASSERT_EQ(e.status, localization::UavTrack::kTracked) << e.detail;
        const auto truth = s.trueErrors(i, T_G_V[i]);
        EXPECT_LT((e.e_v - truth.e_v).norm(), 1e-6) << "trial " << trial << " drone " << i;
        EXPECT_LT((e.e_omega - truth.e_w).norm(), 1e-6) << "trial " << trial << " drone " << i;
      }
      // Each drone's pose in G, from the reference object's, and the mothership's once.
      ASSERT_EQ(out.poses.size(), 4u) << ::testing::PrintToString(out.counters);
      for (const UavPose& p : out.poses) {
        for (std::size_t i = 0; i < 3; ++i) {
          if (p.vehicle_id != runtime::stableId(s.drone(i).id)) continue;
          EXPECT_LT((p.estimate.T_G_V.translation() - T_G_V[i].translation()).norm(), 1e-6);
        }
      }
    }
  }
}

/// Pixel noise of σ on every corner of every view (each view's covariance says σ).
localization::FrameObservations withNoise(localization::FrameObservations f, double sigma_px, std::mt19937& rng) {
  std::normal_distribution<double> n(0, sigma_px);
  for (auto& view : f.targets)
    for (std::size_t k = 0; k < 4; ++k) {
      view.corners_px[k] += Eigen::Vector2d(n(rng), n(rng));
      view.covariances_px2[k] = Eigen::Matrix2d::Identity() * sigma_px * sigma_px;
    }
  return f;
}

TEST(UavCore, PoseCovariancesAreHonestTheCamerasLeverArmIncluded) {
  // The mothership's camera 9 m or so from the reference object: its attitude error moves the camera and
  // every drone by about the distance times the angle. Mean NEES of each pose over noisy copies of one
  // frame: χ²₆ has mean 6 (400 trials: 6 ± 0.34 at 95%). Measured: mothership 17.6, drones 11.0-12.1; with
  // the lever arm left out (the covariance before) 99,755 and 2,021-6,825. What remains is the plane pose
  // of one target far away and face-on, whose first-order covariance is optimistic on its own: a 0.8 m
  // target at 9 m, 0.3 px, has a mean NEES of 13 face-on, 9.4 turned 0.3 rad, 6.0 at 2-5 m.
  const MothershipSite s;
  const UavGoal goal = s.goal();
  const UavHomographyCore homographies(*uavSiteFrom(s.site, "mothership", &goal).site, goal);
  // Every noisy copy on its own (a fresh track: its first fix is the view's pose): what is measured is the
  // covariance of one view.
  std::mt19937 rng(11);
  std::vector<Pose> T_G_V;
  const double t = 20.0;
  const localization::FrameObservations exact = s.randomFrame(t, 1'000'000'000, rng, T_G_V);
  std::map<std::uint64_t, Pose> truth;
  truth[runtime::stableId(s.mothership().id)] = scenario::vehiclePoseAt(s.mothership(), t);
  for (std::size_t i = 0; i < 3; ++i) truth[runtime::stableId(s.drone(i).id)] = T_G_V[i];
  std::map<std::uint64_t, std::pair<double, int>> nees;  // sum, count
  constexpr int kTrials = 400;
  for (int trial = 0; trial < kTrials; ++trial) {
    localization::FrameObservations f = withNoise(exact, 0.3, rng);
    f.stamp_ns = exact.stamp_ns + trial;
    UavCore core(*uavSiteFrom(s.site, "mothership", nullptr).site);
    for (const UavPose& p : process(homographies, core, f).poses) {
      const mapping::Vector6 e = mapping::poseDifference(p.estimate.T_G_V, truth.at(p.vehicle_id));
      auto& [sum, count] = nees[p.vehicle_id];
      sum += e.dot(p.estimate.covariance.ldlt().solve(e));
      ++count;
    }
  }
  ASSERT_EQ(nees.size(), 4u);
  for (const auto& [id, sum_count] : nees) {
    const double mean = sum_count.first / sum_count.second;
    std::printf("vehicle %llu: mean NEES %.2f over %d poses\n", static_cast<unsigned long long>(id), mean,
                sum_count.second);
    EXPECT_GT(sum_count.second, kTrials * 9 / 10);
    EXPECT_GT(mean, 4.0) << id;
    EXPECT_LT(mean, 25.0) << id;
  }
}

TEST(UavCore, TheMothershipsTrackWeighsItsViews) {
  // The mothership on its path at 30 Hz, its camera's view of the reference object 9 m away with 0.05 px
  // of noise: one view leaves its position uncertain by several cm (the attitude's lever arm). The track
  // weighs the views: what goes out is more accurate than one view, and as honest (mean NEES over the run).
  const MothershipSite s;
  const UavGoal goal = s.goal();
  const UavHomographyCore homographies(*uavSiteFrom(s.site, "mothership", &goal).site, goal);
  UavCore tracked(*uavSiteFrom(s.site, "mothership", nullptr).site);
  std::mt19937 rng(3);
  const std::uint64_t mothership_id = runtime::stableId(s.mothership().id);
  std::map<std::string, int> counters;
  double sum2_tracked = 0, sum2_view = 0, sum_nees = 0;
  int published = 0, frames = 0;
  for (double t = 10.0; t < 20.0; t += 1.0 / 30, ++frames) {
    std::vector<Pose> T_G_V;
    const auto stamp = static_cast<std::int64_t>(t * 1e9);
    const localization::FrameObservations f = withNoise(s.randomFrame(t, stamp, rng, T_G_V), 0.05, rng);
    const Pose truth = scenario::vehiclePoseAt(s.mothership(), t);
    const UavOutcome out = process(homographies, tracked, f);
    for (const std::string& c : out.counters) ++counters[c];
    UavCore single(*uavSiteFrom(s.site, "mothership", nullptr).site);
    for (const UavPose& p : process(homographies, single, f).poses)
      if (p.vehicle_id == mothership_id)
        sum2_view += (p.estimate.T_G_V.translation() - truth.translation()).squaredNorm();
    for (const UavPose& p : out.poses) {
      if (p.vehicle_id != mothership_id) continue;
      const mapping::Vector6 e = mapping::poseDifference(p.estimate.T_G_V, truth);
      sum_nees += e.dot(p.estimate.covariance.ldlt().solve(e));
      sum2_tracked += e.head<3>().squaredNorm();
      ++published;
    }
  }
  const double rms_view = std::sqrt(sum2_view / frames), rms_tracked = std::sqrt(sum2_tracked / published);
  std::printf(
      "%d frames: %d mothership poses, position RMS %.1f mm (one view: %.1f mm), mean NEES %.2f, "
      "%d outliers\n",
      frames, published, 1e3 * rms_tracked, 1e3 * rms_view, sum_nees / published,
      counters["mothership.outlier"]);
  EXPECT_EQ(counters["mothership.started"], 1);
  EXPECT_GT(published, frames * 95 / 100);
  EXPECT_LT(rms_tracked, 0.7 * rms_view);
  EXPECT_GT(sum_nees / published, 3.0);
  EXPECT_LT(sum_nees / published, 12.6);  // χ²₆ at 95% for one pose; the run's mean well inside it
}

TEST(UavCore, ADroneOutOfViewIsLostAndTheOthersAreTracked) {
  const MothershipSite s;
  const UavGoal goal = s.goal();
  const UavHomographyCore homographies(*uavSiteFrom(s.site, "mothership", &goal).site, goal);
  UavCore core(*uavSiteFrom(s.site, "mothership", nullptr).site);
  const Pose T_G_C = scenario::cameraPoseAt(s.mothership(), s.camera(), 0);
  localization::FrameObservations f;
  f.camera_id = runtime::stableId(s.camera().id);
  f.stamp_ns = 5;
  f.targets.push_back(observe(s.reference(), s.reference().T_G_T, s.camera().intrinsics, T_G_C, 0.05));
  f.targets.push_back(observe(s.droneTarget(1), *s.drone(1).desired_pose * s.droneTarget(1).T_V_T, s.camera().intrinsics,
                              T_G_C, 0.05));
  const UavOutcome out = process(homographies, core, f);
  ASSERT_EQ(out.errors.size(), 3u);
  EXPECT_EQ(out.errors[0].status, localization::UavTrack::kLost);
  EXPECT_EQ(out.errors[1].status, localization::UavTrack::kTracked) << out.errors[1].detail;
  EXPECT_LT(Eigen::Vector3d(out.errors[1].e_v.data()).norm(), 1e-6);  // at its desired pose
  EXPECT_EQ(out.errors[2].status, localization::UavTrack::kLost);
  // Without the reference object nobody is tracked.
  f.targets.erase(f.targets.begin());
  f.stamp_ns = 6;
  const UavOutcome without = process(homographies, core, f);
  ASSERT_EQ(without.errors.size(), 3u);
  for (const auto& e : without.errors) EXPECT_EQ(e.status, localization::UavTrack::kLost);
  EXPECT_TRUE(without.poses.empty());
}

TEST(UavCore, ADroneThatCannotBeSolvedOrIsTooUncertainIsAmbiguousAndHasNoPose) {
  const MothershipSite s;
  const UavGoal goal = s.goal();
  const UavHomographyCore homographies(*uavSiteFrom(s.site, "mothership", &goal).site, goal);
  std::mt19937 rng(5);
  std::vector<Pose> T_G_V;
  localization::FrameObservations f = s.randomFrame(3.0, 10, rng, T_G_V);
  // Drone 1's corners on one line: its G cannot be estimated.
  auto& c = f.targets[1].corners_px;
  for (std::size_t k = 0; k < 4; ++k) c[k].y() = c[0].y() + 0.5 * (c[k].x() - c[0].x());
  UavCore core(*uavSiteFrom(s.site, "mothership", nullptr).site);
  const auto samples = homographies.onFeatures(f);
  ASSERT_EQ(samples.size(), 3u);
  EXPECT_EQ(samples[0].status, localization::UavTrack::kAmbiguous);
  EXPECT_NE(samples[0].detail.find("G"), std::string::npos) << samples[0].detail;
  UavOutcome out;
  for (const auto& h : samples) {
    const UavOutcome one = core.onHomography(h);
    out.errors.insert(out.errors.end(), one.errors.begin(), one.errors.end());
    out.poses.insert(out.poses.end(), one.poses.begin(), one.poses.end());
  }
  ASSERT_EQ(out.errors.size(), 3u);
  EXPECT_EQ(out.errors[0].status, localization::UavTrack::kAmbiguous);
  EXPECT_EQ(out.errors[1].status, localization::UavTrack::kTracked) << out.errors[1].detail;
  for (const auto& p : out.poses) EXPECT_NE(p.vehicle_id, runtime::stableId(s.drone(0).id));
  // Errors whose uncertainty exceeds max_sigma: ambiguous, not steered by.
  UavOptions strict;
  strict.max_sigma = 1e-9;
  UavCore doubtful(*uavSiteFrom(s.site, "mothership", nullptr).site, strict);
  const UavOutcome uncertain = doubtful.onHomography(samples[1]);
  ASSERT_EQ(uncertain.errors.size(), 1u);
  EXPECT_EQ(uncertain.errors[0].status, localization::UavTrack::kAmbiguous);
  EXPECT_NE(uncertain.errors[0].detail.find("uncertainty"), std::string::npos) << uncertain.errors[0].detail;
  for (const auto& p : uncertain.poses) EXPECT_NE(p.vehicle_id, runtime::stableId(s.drone(1).id));
}

TEST(UavCore, ASampleReadOffTheWireGivesTheFusionWhatTheInProcessOneDoes) {
  const MothershipSite s;
  const UavGoal goal = s.goal(0.3);
  const UavHomographyCore homographies(*uavSiteFrom(s.site, "mothership", &goal).site, goal);
  std::mt19937 rng(3);
  std::vector<Pose> T_G_V;
  localization::FrameObservations f = s.randomFrame(12.0, 77, rng, T_G_V);
  f.targets.erase(f.targets.begin() + 3);  // drone 3 lost
  const auto samples = homographies.onFeatures(runtime::toFrameObservations(runtime::toMessage(f)));
  ASSERT_EQ(samples.size(), 3u);
  UavCore in_process(*uavSiteFrom(s.site, "mothership", nullptr).site);
  UavCore off_the_wire(*uavSiteFrom(s.site, "mothership", nullptr).site);
  for (const auto& sample : samples) {
    const localization::UavHomographySample read = runtime::toUavHomographySample(runtime::toMessage(sample));
    EXPECT_EQ(read.drone.has_value(), sample.drone.has_value());
    EXPECT_EQ(read.status, sample.status);
    const UavOutcome a = in_process.onHomography(sample);
    const UavOutcome b = off_the_wire.onHomography(read);
    ASSERT_EQ(a.errors.size(), 1u);
    ASSERT_EQ(b.errors.size(), 1u);
    // The wire carries every field the fusion uses, bit for bit.
    EXPECT_EQ(runtime::toMessage(a.errors[0], 1), runtime::toMessage(b.errors[0], 1));
    ASSERT_EQ(a.poses.size(), b.poses.size());
    for (std::size_t k = 0; k < a.poses.size(); ++k)
      EXPECT_EQ(runtime::toMessage(a.poses[k].estimate, a.poses[k].vehicle_id, 1, a.poses[k].stamp_ns),
                runtime::toMessage(b.poses[k].estimate, b.poses[k].vehicle_id, 1, b.poses[k].stamp_ns));
  }
  EXPECT_EQ(samples[2].status, localization::UavTrack::kLost);
  // A goal's corners keep their family and code through the goal file and the wire.
  const localization::TargetView& view = goal.targets[0];
  const msg::TargetObservation o = runtime::toMessage(view);
  EXPECT_EQ(o.family, "apriltag36h11");
  EXPECT_EQ(o.code, view.code);
  const auto back = runtime::toTargetView(o);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(back.corners_px[k], view.corners_px[k]);
    EXPECT_EQ(back.covariances_px2[k], view.covariances_px2[k]);
  }
  const auto reread = homography::goalFromJson(homography::goalToJson(goal), "goal");
  ASSERT_TRUE(reread.goal) << reread.error;
  ASSERT_EQ(reread.goal->targets.size(), goal.targets.size());
  for (std::size_t t = 0; t < goal.targets.size(); ++t) {
    EXPECT_EQ(reread.goal->targets[t].target_id, goal.targets[t].target_id);
    EXPECT_EQ(reread.goal->targets[t].code, goal.targets[t].code);
    EXPECT_LT((reread.goal->targets[t].corners_px[2] - goal.targets[t].corners_px[2]).norm(), 1e-9);
  }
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
