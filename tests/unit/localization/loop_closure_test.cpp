#include "localization/loop_closure.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

namespace daisy::localization {
namespace {

constexpr int kTargets = 8;
constexpr double kSpacing = 0.8;
constexpr std::uint64_t kOwnSource = 100, kOtherSource = 200;

/// An aisle of overhead tags (the first surveyed, the others chained once from a pose that drifted:
/// 1.5 cm and 4 mrad further off per target) and an upward camera on a vehicle driving under them.
struct Aisle {
  std::vector<Pose> truth;
  mapping::TargetMap map;
  RigCamera camera;
  std::mt19937 rng{3};

  Aisle() {
    camera.K << 500, 0, 320, 0, 500, 240, 0, 0, 1;
    for (int j = 0; j < kTargets; ++j) {
      Pose T = Pose::Identity();
      T.linear() = (Eigen::AngleAxisd(0.6 * j, Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                       .toRotationMatrix();
      T.translation() = Eigen::Vector3d(kSpacing * j, 0.05 * std::cos(j), 2.5);
      truth.push_back(T);
      mapping::TargetInfo info{static_cast<std::uint64_t>(j + 1), "t" + std::to_string(j), "apriltag36h11",
                               static_cast<std::uint32_t>(j), 0.3, 0.3};
      if (j == 0) {
        map.addSurveyed(info, T);
        continue;
      }
      map.addTarget(info);
      mapping::TargetObservation o;
      mapping::Vector6 drift;
      drift << 0, 0.015 * j, 0, 0, 0, 0.004 * j;
      o.T_G_T = mapping::applyPerturbation(drift, T);
      o.covariance = 1e-4 * Matrix6::Identity();
      o.localizer_depth = j - 1;
      EXPECT_EQ(map.observe(info.target_id, o), mapping::ObserveResult::kFused);
    }
  }

  /// The sightings of every target in view of the vehicle at x (heading 0 or π).
  std::vector<Sighting> sightingsAt(const Pose& T_G_V) {
    std::vector<Sighting> out;
    std::normal_distribution<double> pixel(0, 0.3);
    for (int j = 0; j < kTargets; ++j) {
      Sighting s;
      s.camera = &camera;
      s.view.target_id = static_cast<std::uint64_t>(j + 1);
      s.corners_T = mapping::targetCorners(map.find(s.view.target_id)->info);
      bool inside = true;
      for (int i = 0; i < 4; ++i) {
        const Eigen::Vector3d p_C = (T_G_V * camera.T_V_C).inverse() * (truth[j] * s.corners_T[i]);
        const Eigen::Vector2d u = (camera.K * p_C).hnormalized();
        inside = inside && p_C.z() > 0 && u.x() > 0 && u.x() < 640 && u.y() > 0 && u.y() < 480;
        s.view.corners_px[i] = u + Eigen::Vector2d(pixel(rng), pixel(rng));
        s.view.covariances_px2[i] = 0.09 * Eigen::Matrix2d::Identity();
      }
      if (inside) out.push_back(s);
    }
    return out;
  }

  static VehicleEstimate vehicleAt(double x, bool back) {
    VehicleEstimate e;
    e.T_G_V.translation() = Eigen::Vector3d(x, 0, 0);
    e.T_G_V.linear() = Eigen::AngleAxisd(back ? M_PI : 0.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return e;
  }

  double error(int j) const {
    return (map.find(static_cast<std::uint64_t>(j + 1))->T_G_T.translation() - truth[j].translation()).norm();
  }
};

TEST(LoopCloser, ClosesWhenTheChainComesBackAndPullsItToTheCorners) {
  Aisle aisle;
  LoopCloser closer({}, true, kOwnSource);
  std::int64_t stamp = 0;
  const double end = kSpacing * (kTargets - 1);
  for (double x = 0; x <= end; x += 0.05, stamp += 100'000'000) {
    const auto v = Aisle::vehicleAt(x, false);
    closer.addInstant(aisle.map, aisle.sightingsAt(v.T_G_V), v, stamp);
    EXPECT_FALSE(closer.pending()) << "no loop on the way out, at x = " << x;
  }
  bool closed_on_the_way_back = false;
  for (double x = end; x >= 0 && !closed_on_the_way_back; x -= 0.05, stamp += 100'000'000) {
    const auto v = Aisle::vehicleAt(x, true);
    closer.addInstant(aisle.map, aisle.sightingsAt(v.T_G_V), v, stamp);
    closed_on_the_way_back = closer.pending();
  }
  ASSERT_TRUE(closed_on_the_way_back);
  double before = 0;
  for (int j = 1; j < kTargets; ++j) before = std::max(before, aisle.error(j));
  const auto revision = aisle.map.revision();
  const auto closure = closer.closeIfDue(aisle.map, stamp);
  ASSERT_TRUE(closure.has_value());
  EXPECT_EQ(closure->trigger, "revisit");
  ASSERT_FALSE(closure->rejected) << closure->graph.message;
  EXPECT_EQ(closure->changed_targets.size(), static_cast<std::size_t>(kTargets - 1));
  EXPECT_GT(aisle.map.revision(), revision);
  double after = 0;
  for (int j = 1; j < kTargets; ++j) after = std::max(after, aisle.error(j));
  std::printf("worst target %.1f mm before, %.2f mm after (%zu keyframes)\n", before * 1e3, after * 1e3,
              closer.graph().keyframes().size());
  EXPECT_LT(after, 0.1 * before);
  EXPECT_FALSE(closer.pending());
  EXPECT_EQ(aisle.map.find(1)->T_G_T.translation(), aisle.truth[0].translation()) << "surveyed: untouched";
}

TEST(LoopCloser, KeepsAKeyframeOnlyWhenTheVehicleMovedOrSeesSomethingNew) {
  Aisle aisle;
  LoopCloser closer({}, true, kOwnSource);
  const auto v = Aisle::vehicleAt(0.4, false);
  for (int i = 0; i < 10; ++i) closer.addInstant(aisle.map, aisle.sightingsAt(v.T_G_V), v, i);
  EXPECT_EQ(closer.graph().keyframes().size(), 1u);
  const auto moved = Aisle::vehicleAt(0.6, false);
  closer.addInstant(aisle.map, aisle.sightingsAt(moved.T_G_V), moved, 11);
  EXPECT_EQ(closer.graph().keyframes().size(), 2u);
}

TEST(LoopCloser, AnotherRobotsFirstRecordOfAnOwnTargetClosesALoop) {
  Aisle aisle;
  LoopCloser closer({}, true, kOwnSource);
  for (double x = 0; x <= 2.0; x += 0.2) {
    const auto v = Aisle::vehicleAt(x, false);
    closer.addInstant(aisle.map, aisle.sightingsAt(v.T_G_V), v, static_cast<std::int64_t>(x * 1e9));
  }
  ASSERT_FALSE(closer.pending());
  mapping::ExternalEstimate record;
  record.source_id = kOtherSource;
  record.status = mapping::TargetStatus::kCalibrated;
  record.T_G_T = aisle.truth[3];
  record.covariance = 1e-6 * Matrix6::Identity();
  record.revision = 1;
  closer.noteFleetRecord(aisle.map, 4, kOwnSource);
  EXPECT_FALSE(closer.pending()) << "this robot's own record is no loop";
  closer.noteFleetRecord(aisle.map, 1, kOtherSource);
  EXPECT_FALSE(closer.pending()) << "a surveyed target is no loop";
  ASSERT_EQ(aisle.map.mergeExternal(4, record), mapping::RecordResult::kStored);
  closer.noteFleetRecord(aisle.map, 4, kOtherSource);
  ASSERT_TRUE(closer.pending());
  const auto closure = closer.closeNow(aisle.map);
  ASSERT_TRUE(closure && !closure->rejected);
  EXPECT_EQ(closure->trigger, "fleet");
  EXPECT_LT(aisle.error(3), 0.002) << "held by the other robot's estimate";
  closer.noteFleetRecord(aisle.map, 4, kOtherSource);
  EXPECT_FALSE(closer.pending()) << "only its first record";
}

}  // namespace
}  // namespace daisy::localization
