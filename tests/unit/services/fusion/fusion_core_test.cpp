#include "fusion/fusion_core.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fusion_test_support.hpp"
#include "geometry/rotation.hpp"
#include "homography/homography_core.hpp"

namespace daisy::services::fusion {
namespace {

using testing::cameraInfo;
using testing::exactFeatures;

constexpr std::int64_t kEpoch = 1'700'000'000'000'000'000;
std::int64_t stampAt(double t_s) { return kEpoch + static_cast<std::int64_t>(std::llround(t_s * 1e9)); }

class FusionCoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    site_ = testing::loadOrDie("greenhouse-aisle.json");
    vehicle_ = &site_.vehicles.at(0);
  }
  FusionCore makeCore(Estimator primary = Estimator::kRig) {
    FusionCore core(fusionOptionsFor(site_, vehicle_->id, primary), localization::siteTargets(site_));
    for (const auto& c : vehicle_->cameras)
      EXPECT_EQ(core.onCameraInfo(cameraInfo(*vehicle_, c)), localization::CameraDecision::kAccepted);
    return core;
  }
  homography::HomographyCore makeHomographyCore() {
    homography::HomographyCore h(homography::coreOptionsFor(site_, vehicle_->id, 2.0), localization::siteTargets(site_));
    for (const auto& c : vehicle_->cameras) h.setCamera(cameraInfo(*vehicle_, c));
    return h;
  }
  /// Feeds one instant (every camera, and the homographies when `h` is given) and polls at the end.
  std::vector<InstantResult> feed(FusionCore& core, double t_s, homography::HomographyCore* h, std::int64_t now_ns) {
    for (const auto& c : vehicle_->cameras) {
      const auto f = exactFeatures(site_, *vehicle_, c, t_s, stampAt(t_s));
      EXPECT_EQ(core.onFeatures(f, now_ns), InputDecision::kAccepted);
      if (h) {
        for (const auto& e : h->processFrame(f).estimates) core.onHomography(e, now_ns);
      }
    }
    auto results = core.poll(now_ns + 1);
    if (h) {
      for (const auto& r : results)
        for (auto id : r.changed_targets)
          if (auto e = testing::publishedEstimate(core, id, stampAt(t_s))) h->setTarget(id, runtime::toExternalEstimate(*e));
    }
    return results;
  }
  double positionError(const Pose& T_G_V, double t_s) const {
    return (T_G_V.translation() - scenario::vehiclePoseAt(*vehicle_, t_s).translation()).norm();
  }
  double yawError(const Pose& T_G_V, double t_s) const {
    return geometry::rotationAngle(T_G_V.linear() * scenario::vehiclePoseAt(*vehicle_, t_s).linear().transpose());
  }

  scenario::Scenario site_;
  const scenario::Vehicle* vehicle_ = nullptr;
};

TEST_F(FusionCoreTest, SiteCarriesOnlySurveyedPoses) {
  const auto site = localization::siteTargets(site_);
  ASSERT_EQ(site.size(), site_.targets.size());
  for (std::size_t i = 0; i < site.size(); ++i) EXPECT_EQ(site[i].surveyed_T_G_T.has_value(), site_.targets[i].surveyed);
}

TEST_F(FusionCoreTest, RigAndSeedLocalizeFromTheSurveyedTargetWithExactCorners) {
  FusionCore core = makeCore();
  auto h = makeHomographyCore();
  const auto results = feed(core, 0.5, &h, stampAt(0.5));
  ASSERT_EQ(results.size(), 1u);
  const InstantResult& r = results[0];
  ASSERT_TRUE(r.rig);
  ASSERT_TRUE(r.seed);
  EXPECT_LT(positionError(r.rig->T_G_V, 0.5), 1e-6);
  EXPECT_LT(yawError(r.rig->T_G_V, 0.5), 1e-8);
  EXPECT_LT(positionError(r.seed->T_G_V, 0.5), 1e-4);
  EXPECT_LT(yawError(r.seed->T_G_V, 0.5), 1e-5);
  ASSERT_EQ(r.poses.size(), 2u);
  EXPECT_EQ(r.poses[0].source_id, runtime::stableId("fusion/wmr1"));
  EXPECT_EQ(r.poses[1].source_id, runtime::stableId("fusion/wmr1/seed"));
  ASSERT_FALSE(r.seed->sources.empty());
  for (const auto& s : r.seed->sources) EXPECT_TRUE(s.paper_case == 2 || s.paper_case == 3);
  for (const auto& s : r.rig->sources) EXPECT_EQ(s.paper_case, 0);
  // A planar estimate: covariance only over x, y, yaw, positive there.
  EXPECT_GT(r.rig->covariance(0, 0), 0);
  EXPECT_GT(r.rig->covariance(5, 5), 0);
  EXPECT_EQ(r.rig->covariance(2, 2), 0);
  EXPECT_GT(r.seed->covariance(0, 0), 0);
}

TEST_F(FusionCoreTest, ChainsTargetsAlongTheAisleWithinTwoMillimetresFromExactCorners) {
  for (Estimator primary : {Estimator::kRig, Estimator::kSeed}) {
    FusionCore core = makeCore(primary);
    auto h = makeHomographyCore();
    int poses = 0;
    double worst = 0;
    for (double t = 0; t <= 17.0; t += 0.1) {
      for (const auto& r : feed(core, t, &h, stampAt(t))) {
        if (r.poses.empty()) continue;
        const VehicleEstimate& e = r.poses[0].estimate;
        const double error = positionError(e.T_G_V, t);
        if (e.coasted_ns > 0) {
          // The seed method loses the vehicle just after it starts; its coast is as sure as its covariance.
          EXPECT_LT(error, 3 * std::sqrt(e.covariance(0, 0) + e.covariance(1, 1))) << t;
          continue;
        }
        ++poses;
        worst = std::max(worst, error);
      }
    }
    // The seed method loses the vehicle when a00 leaves the view unless a chained target is calibrated.
    EXPECT_GT(poses, primary == Estimator::kRig ? 160 : 25) << toString(primary);
    EXPECT_LT(worst, 0.002) << toString(primary);
    int calibrated = 0, chained = 0;
    for (const auto& t : site_.targets) {
      const auto* e = core.map().find(testing::targetIdOf(t));
      ASSERT_NE(e, nullptr);
      if (e->status == mapping::TargetStatus::kUnknown) continue;
      calibrated += e->status == mapping::TargetStatus::kCalibrated;
      ++chained;
      EXPECT_LT((e->T_G_T.translation() - t.T_G_T.translation()).norm(), 0.002) << t.id << " " << toString(primary);
    }
    // The vehicle reaches x = 7.3 m: the rig estimator calibrates a01..a08 on the way. The seed method's
    // decomposition of four corners is much less certain (its covariance says so, and the rule keeps its
    // targets chained at 0.05 px corner noise); its chained targets are still exact.
    if (primary == Estimator::kRig) {
      EXPECT_GE(calibrated, 7);
    }
    EXPECT_GE(chained, 1) << toString(primary);
  }
}

TEST_F(FusionCoreTest, AMisreadTargetIsGatedOutPublishesOnlyTheCoastAndChainsNothing) {
  FusionCore core = makeCore();
  auto h = makeHomographyCore();
  for (double t = 0; t <= 3.0; t += 1.0 / 30) feed(core, t, &h, stampAt(t));
  // One camera's instant sees one target, misread as another localizing target of the map: the pose from
  // it is as exact as ever, but where that other target would put the vehicle.
  const double t = 3.0 + 1.0 / 30;
  auto f = exactFeatures(site_, *vehicle_, vehicle_->cameras.front(), t, stampAt(t));
  ASSERT_FALSE(f.targets.empty());
  f.targets.resize(1);
  std::uint64_t misread = 0;
  for (const auto& [id, entry] : core.map().entries())
    if (entry.localizes() && id != f.targets[0].target_id &&
        (entry.T_G_T.translation() - core.map().find(f.targets[0].target_id)->T_G_T.translation()).norm() > 0.3)
      misread = id;
  ASSERT_NE(misread, 0u) << "no other localizing target";
  f.targets[0].target_id = misread;
  const std::map<std::uint64_t, mapping::MapEntry> before = core.map().entries();
  EXPECT_EQ(core.onFeatures(f, stampAt(t)), InputDecision::kAccepted);
  const auto misled = core.poll(stampAt(t) + 100'000'000);  // past the wait for the other camera
  ASSERT_EQ(misled.size(), 1u);
  ASSERT_TRUE(misled[0].rig);
  EXPECT_GT(positionError(misled[0].rig->T_G_V, t), 0.3);
  ASSERT_TRUE(misled[0].track);
  EXPECT_EQ(misled[0].track->decision, localization::TrackDecision::kOutlier);
  // Only the track's coasted pose goes out in its place.
  ASSERT_EQ(misled[0].poses.size(), 1u);
  EXPECT_EQ(misled[0].poses[0].source_id, core.options().source_id);
  EXPECT_GT(misled[0].poses[0].estimate.coasted_ns, 0);
  EXPECT_TRUE(misled[0].poses[0].estimate.sources.empty());
  EXPECT_LT(positionError(misled[0].poses[0].estimate.T_G_V, t), 0.01);
  EXPECT_TRUE(misled[0].changed_targets.empty());
  EXPECT_NE(std::find(misled[0].counters.begin(), misled[0].counters.end(), "track.outlier"), misled[0].counters.end());
  for (const auto& [id, entry] : core.map().entries()) EXPECT_EQ(entry.revision, before.at(id).revision) << id;
  // The next right instant goes out as before.
  const double next = t + 1.0 / 30;
  const auto results = feed(core, next, &h, stampAt(next));
  ASSERT_EQ(results.size(), 1u);
  ASSERT_FALSE(results[0].poses.empty());
  EXPECT_EQ(results[0].track->decision, localization::TrackDecision::kConsistent);
  EXPECT_LT(positionError(results[0].poses[0].estimate.T_G_V, next), 1e-4);
}

TEST_F(FusionCoreTest, WithNoTargetInViewThePoseCoastsForASecondAndTheCorrectionIsReported) {
  FusionCore core = makeCore();
  auto h = makeHomographyCore();
  for (double t = 0; t <= 3.0; t += 1.0 / 30) feed(core, t, &h, stampAt(t));
  // Both cameras see nothing for 1.5 s (frames with no target).
  const auto blind = [&](double t) {
    std::vector<InstantResult> out;
    for (const auto& camera : vehicle_->cameras) {
      auto f = exactFeatures(site_, *vehicle_, camera, t, stampAt(t));
      f.targets.clear();
      EXPECT_EQ(core.onFeatures(f, stampAt(t)), InputDecision::kAccepted);
    }
    for (auto& r : core.poll(stampAt(t))) out.push_back(std::move(r));
    return out;
  };
  int coasted = 0, silent = 0;
  double previous_variance = 0;
  for (int k = 1; k <= 45; ++k) {
    const double t = 3.0 + k / 30.0;
    const auto results = blind(t);
    ASSERT_EQ(results.size(), 1u) << t;
    const InstantResult& r = results[0];
    EXPECT_FALSE(r.rig || r.seed) << t;
    if (r.poses.empty()) {
      ++silent;
      continue;
    }
    ASSERT_EQ(r.poses.size(), 1u) << "only the primary coasts";
    const VehicleEstimate& e = r.poses[0].estimate;
    EXPECT_GT(e.coasted_ns, 0);
    EXPECT_LT(positionError(e.T_G_V, t), 0.01) << "the robot drives straight at constant speed, " << t;
    EXPECT_GT(e.covariance(0, 0), previous_variance) << t;
    previous_variance = e.covariance(0, 0);
    EXPECT_NE(std::find(r.counters.begin(), r.counters.end(), "coasted.poses"), r.counters.end());
    EXPECT_TRUE(r.changed_targets.empty());
    ++coasted;
  }
  // max_coast 1 s at 30 Hz: 30 coasted poses, then none until the targets return.
  EXPECT_EQ(coasted, 30);
  EXPECT_EQ(silent, 15);
  const double back = 3.0 + 46 / 30.0;
  const auto results = feed(core, back, &h, stampAt(back));
  ASSERT_EQ(results.size(), 1u);
  ASSERT_FALSE(results[0].poses.empty());
  EXPECT_EQ(results[0].poses[0].estimate.coasted_ns, 0);
  ASSERT_TRUE(results[0].recovery);
  EXPECT_NEAR(static_cast<double>(results[0].recovery->since_fix_ns) * 1e-9, 46 / 30.0, 1e-6);
  EXPECT_LT(results[0].recovery->correction_m, 0.01);
  EXPECT_NE(std::find(results[0].counters.begin(), results[0].counters.end(), "coasted.recoveries"),
            results[0].counters.end());
}

TEST_F(FusionCoreTest, AnEstimateLessSureThanTheBoundIsNotPublished) {
  FusionOptions options = fusionOptionsFor(site_, vehicle_->id, Estimator::kRig);
  options.max_position_sigma_m = 1e-9;  // every estimate is less sure than that
  FusionCore core(options, localization::siteTargets(site_));
  for (const auto& c : vehicle_->cameras) core.onCameraInfo(cameraInfo(*vehicle_, c));
  auto h = makeHomographyCore();
  const auto results = feed(core, 0.5, &h, stampAt(0.5));
  ASSERT_EQ(results.size(), 1u);
  EXPECT_FALSE(results[0].rig || results[0].seed);
  EXPECT_TRUE(results[0].poses.empty());
  for (const char* counter : {"skipped.uncertain_rig", "skipped.uncertain_seed", "skipped.no_estimate"})
    EXPECT_NE(std::find(results[0].counters.begin(), results[0].counters.end(), counter), results[0].counters.end())
        << counter;
}

TEST_F(FusionCoreTest, AirVehicleIsEstimatedWithSixDegreesOfFreedom) {
  site_.vehicles[0].kind = scenario::VehicleKind::kAir;
  FusionCore core = makeCore();
  EXPECT_TRUE(core.options().air_vehicle);
  auto h = makeHomographyCore();
  const auto results = feed(core, 0.5, &h, stampAt(0.5));
  ASSERT_EQ(results.size(), 1u);
  ASSERT_TRUE(results[0].rig);
  EXPECT_LT(positionError(results[0].rig->T_G_V, 0.5), 1e-6);
  EXPECT_LT(yawError(results[0].rig->T_G_V, 0.5), 1e-8);
  // Height, roll and pitch are estimated too.
  EXPECT_GT(results[0].rig->covariance(2, 2), 0);
  EXPECT_GT(results[0].rig->covariance(3, 3), 0);
}

TEST_F(FusionCoreTest, WaitsForEveryCameraUntilTheTimeout) {
  FusionCore core = makeCore();
  const auto& fwd = vehicle_->cameras.at(0);
  const auto& rev = vehicle_->cameras.at(1);
  const std::int64_t now = stampAt(0.5);
  // Both cameras have been live.
  core.onFeatures(exactFeatures(site_, *vehicle_, fwd, 0.4, stampAt(0.4)), now - 100'000'000);
  core.onFeatures(exactFeatures(site_, *vehicle_, rev, 0.4, stampAt(0.4)), now - 100'000'000);
  EXPECT_EQ(core.poll(now - 100'000'000).size(), 1u);
  core.onFeatures(exactFeatures(site_, *vehicle_, fwd, 0.5, stampAt(0.5)), now);
  EXPECT_TRUE(core.poll(now + 5'000'000).empty());
  ASSERT_TRUE(core.nextDeadline());
  EXPECT_EQ(*core.nextDeadline(), now + core.options().sync.wait_timeout_ns);
  const auto results = core.poll(now + core.options().sync.wait_timeout_ns);
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(results[0].cameras, 1);
  EXPECT_TRUE(results[0].rig);
  // The reverse camera's late frame is stale now.
  const auto late = core.onFeatures(exactFeatures(site_, *vehicle_, rev, 0.5, stampAt(0.5)), now + 30'000'000);
  EXPECT_EQ(late, InputDecision::kStale);
  EXPECT_EQ(runtime::counterName(late), "dropped.stale");
}

TEST_F(FusionCoreTest, CompleteInstantIsEstimatedAtOnce) {
  FusionCore core = makeCore();
  auto h = makeHomographyCore();
  feed(core, 0.4, &h, stampAt(0.4));
  const std::int64_t now = stampAt(0.5);
  for (const auto& c : vehicle_->cameras) {
    const auto f = exactFeatures(site_, *vehicle_, c, 0.5, stampAt(0.5));
    core.onFeatures(f, now);
    if (&c == &vehicle_->cameras.front()) {
      EXPECT_TRUE(core.poll(now).empty());  // the reverse camera is missing
    }
    for (const auto& e : h.processFrame(f).estimates) core.onHomography(e, now);
  }
  EXPECT_EQ(core.poll(now).size(), 1u);  // no timeout needed
}

TEST_F(FusionCoreTest, DeadHomographyServiceIsNotWaitedFor) {
  FusionCore core = makeCore();
  auto h = makeHomographyCore();
  feed(core, 0.4, &h, stampAt(0.4));  // homographies alive at 0.4 s
  const std::int64_t later = stampAt(0.4) + core.options().sync.liveness_ns + 1;
  for (const auto& c : vehicle_->cameras) core.onFeatures(exactFeatures(site_, *vehicle_, c, 1.0, stampAt(1.0)), later);
  const auto results = core.poll(later);
  ASSERT_EQ(results.size(), 1u);
  EXPECT_TRUE(results[0].rig);
  EXPECT_FALSE(results[0].seed);
  EXPECT_EQ(results[0].poses.size(), 1u);
}

TEST_F(FusionCoreTest, DropsBadInputByReason) {
  FusionCore core = makeCore();
  const auto& fwd = vehicle_->cameras.at(0);
  const std::int64_t now = stampAt(1.0);
  auto f = exactFeatures(site_, *vehicle_, fwd, 1.0, stampAt(1.0));

  auto other = f;
  other.vehicle_id = runtime::stableId("someone-else");
  EXPECT_EQ(core.onFeatures(other, now), InputDecision::kOtherVehicle);
  EXPECT_EQ(runtime::counterName(InputDecision::kOtherVehicle), "ignored.other_vehicle");
  auto unknown_camera = f;
  unknown_camera.camera_id = runtime::stableId("no-such-camera");
  EXPECT_EQ(core.onFeatures(unknown_camera, now), InputDecision::kUnknownCamera);
  EXPECT_EQ(runtime::counterName(InputDecision::kUnknownCamera), "dropped.unknown_camera");
  auto future = f;
  future.stamp_ns = now + 10'000'000'000;
  EXPECT_EQ(core.onFeatures(future, now), InputDecision::kFutureStamp);
  auto nan = f;
  ASSERT_FALSE(nan.targets.empty());
  nan.targets[0].corners_px[1].y() = std::nan("");
  EXPECT_EQ(core.onFeatures(nan, now), InputDecision::kNonFinite);
  EXPECT_EQ(core.onFeatures(f, now), InputDecision::kAccepted);
  EXPECT_EQ(runtime::counterName(InputDecision::kAccepted, "features"), "accepted.features");
  EXPECT_EQ(core.onFeatures(f, now), InputDecision::kDuplicate);

  localization::StampedHomography e;
  e.camera_id = runtime::stableId(fwd.id);
  e.vehicle_id = runtime::stableId(vehicle_->id);
  e.stamp_ns = stampAt(1.0);
  e.homography.target_id = runtime::targetKey("apriltag36h11", 400);
  EXPECT_EQ(core.onHomography(e, now), InputDecision::kUnknownTarget);
  e.homography.target_id = runtime::targetKey("apriltag36h11", 0);
  e.camera_id = runtime::stableId("no-such-camera");
  EXPECT_EQ(core.onHomography(e, now), InputDecision::kUnknownCamera);

  auto bad = cameraInfo(*vehicle_, fwd);
  bad.fx_px = -1;
  EXPECT_EQ(core.onCameraInfo(bad), localization::CameraDecision::kInvalidIntrinsics);

  // After the instant at 1.0 s is estimated, anything at or before it is stale.
  core.poll(now + core.options().sync.wait_timeout_ns);
  auto old = exactFeatures(site_, *vehicle_, fwd, 0.9, stampAt(0.9));
  EXPECT_EQ(core.onFeatures(old, now + 30'000'000), InputDecision::kStale);
  // A stream that restarts far in the past (a restarted simulator) is accepted again.
  auto restarted = exactFeatures(site_, *vehicle_, fwd, 0.1, stampAt(1.0) - 6'000'000'000);
  EXPECT_EQ(core.onFeatures(restarted, now + 30'000'000), InputDecision::kRestarted);
}

TEST_F(FusionCoreTest, AnotherVehiclesCalibratedTargetsLocalize) {
  FusionCore first = makeCore();
  for (double t = 0; t <= 17.0; t += 0.1) feed(first, t, nullptr, stampAt(t));
  // A second vehicle (same site) starts at x = 5.3 m, where the surveyed target is out of view.
  FusionCore second = makeCore();
  const double t_far = 13.0;
  EXPECT_TRUE(feed(second, t_far, nullptr, stampAt(t_far)).at(0).poses.empty());
  int shared = 0;
  for (const auto& [id, entry] : first.map().entries()) {
    (void)entry;
    auto e = testing::publishedEstimate(first, id, stampAt(17));
    if (!e) continue;
    e->source_id = runtime::stableId("fusion/wmr2");  // as published by another vehicle's fusion
    shared += second.onMapTarget(id, runtime::toExternalEstimate(*e)) == InputDecision::kAccepted;
  }
  EXPECT_GE(shared, 6);
  const auto results = feed(second, t_far + 0.1, nullptr, stampAt(t_far + 0.1));
  ASSERT_EQ(results.size(), 1u);
  ASSERT_FALSE(results[0].poses.empty());
  EXPECT_LT(positionError(results[0].poses[0].estimate.T_G_V, t_far + 0.1), 0.005);
  // Its own echo is ignored.
  const std::uint64_t a00 = runtime::targetKey("apriltag36h11", 0);
  auto own = testing::publishedEstimate(second, a00, 1);
  ASSERT_TRUE(own);
  EXPECT_EQ(second.onMapTarget(a00, runtime::toExternalEstimate(*own)), InputDecision::kOwnEstimate);
}

TEST_F(FusionCoreTest, MapCarriedOverARestartKeepsLocalizing) {
  FusionCore first = makeCore();
  for (double t = 0; t <= 17.0; t += 0.1) feed(first, t, nullptr, stampAt(t));
  FusionCore restarted(fusionOptionsFor(site_, vehicle_->id, Estimator::kRig), localization::siteTargets(site_), first.map());
  for (const auto& c : vehicle_->cameras) restarted.onCameraInfo(cameraInfo(*vehicle_, c));
  const auto results = feed(restarted, 13.0, nullptr, stampAt(13.0));
  ASSERT_EQ(results.size(), 1u);
  ASSERT_FALSE(results[0].poses.empty());
  EXPECT_LT(positionError(results[0].poses[0].estimate.T_G_V, 13.0), 0.005);
}

TEST(FusionFleet, ThreeRobotsSharingTheirMapsStayWithinAMillimetre) {
  const auto site = testing::loadOrDie("greenhouse-fleet.json");
  std::vector<FusionCore> cores;
  for (const auto& v : site.vehicles) {
    cores.emplace_back(fusionOptionsFor(site, v.id, Estimator::kRig), localization::siteTargets(site));
    for (const auto& c : v.cameras) cores.back().onCameraInfo(cameraInfo(v, c));
  }
  std::vector<int> poses(cores.size(), 0);
  std::vector<double> worst(cores.size(), 0);
  int external_uses = 0;
  for (double t = 0; t <= 70.8; t += 0.1) {
    const std::int64_t stamp = stampAt(t);
    std::vector<msg::TargetEstimate> shared;
    for (std::size_t i = 0; i < cores.size(); ++i) {
      const auto& v = site.vehicles[i];
      for (const auto& c : v.cameras) cores[i].onFeatures(exactFeatures(site, v, c, t, stamp), stamp);
      for (const auto& r : cores[i].poll(stamp + 1)) {
        for (auto id : r.changed_targets)
          if (auto e = testing::publishedEstimate(cores[i], id, stamp)) shared.push_back(*e);
        if (r.poses.empty()) continue;
        ++poses[i];
        const Pose& T = r.poses[0].estimate.T_G_V;
        worst[i] = std::max(worst[i], (T.translation() - scenario::vehiclePoseAt(v, t).translation()).norm());
        for (const auto& s : r.poses[0].estimate.sources) {
          const auto* own = cores[i].map().find(s.target_id);
          external_uses += own && !own->localizes();
        }
      }
    }
    for (auto& core : cores)
      for (const auto& e : shared) core.onMapTarget(e.target_id, runtime::toExternalEstimate(e));
  }
  for (std::size_t i = 0; i < cores.size(); ++i) {
    std::printf("%s: %d poses, worst %.3f mm\n", site.vehicles[i].id.c_str(), poses[i], worst[i] * 1e3);
    EXPECT_GT(poses[i], 250) << site.vehicles[i].id;
    EXPECT_LT(worst[i], 0.001) << site.vehicles[i].id;
  }
  // Some poses rest on a target this robot has not calibrated itself (another robot's estimate).
  std::printf("target uses resting on another robot's estimate: %d\n", external_uses);
  EXPECT_GT(external_uses, 0);
}

}  // namespace
}  // namespace daisy::services::fusion
