#include "mapping/target_map.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "geometry/rotation.hpp"

#include "map_test_support.hpp"

namespace daisy::mapping {
namespace {

TargetInfo tag(std::uint32_t code) {
  return TargetInfo{(1ULL << 32) | code, "t" + std::to_string(code), "apriltag36h11", code, 0.3, 0.3};
}

using testing::diagonalCovariance;
using testing::faceDown;

TargetObservation noisyObservation(const Pose& truth, double sigma_t, double sigma_r, std::mt19937& rng, int depth = 0) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vector6 delta;
  for (int i = 0; i < 6; ++i) delta(i) = n(rng) * (i < 3 ? sigma_t : sigma_r);
  TargetObservation o;
  o.T_G_T = applyPerturbation(delta, truth);
  o.covariance = diagonalCovariance(sigma_t, sigma_r);
  o.localizer_depth = depth;
  return o;
}

TEST(TargetMap, PerturbationRoundTrip) {
  const Pose T = faceDown({1, 2, 3});
  Vector6 delta;
  delta << 0.01, -0.02, 0.03, 0.002, -0.001, 0.004;
  const Pose z = applyPerturbation(delta, T);
  EXPECT_LT((poseDifference(z, T) - delta).norm(), 1e-12);
}

TEST(TargetMap, FusionConvergesAndPromotesByRule) {
  TargetMap map;
  map.addTarget(tag(1));
  const Pose truth = faceDown({1.2, 0.1, 2.5});
  std::mt19937 rng(3);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(map.observe(tag(1).target_id, noisyObservation(truth, 0.01, 0.005, rng)), ObserveResult::kFused);
  EXPECT_EQ(map.find(tag(1).target_id)->status, TargetStatus::kChained);  // 4 < min_observations
  for (int k = 0; k < 200; ++k) map.observe(tag(1).target_id, noisyObservation(truth, 0.01, 0.005, rng));
  const MapEntry* e = map.find(tag(1).target_id);
  EXPECT_EQ(e->status, TargetStatus::kCalibrated);
  EXPECT_EQ(e->observation_count, 204);
  EXPECT_EQ(e->depth, 1);
  // 204 observations of sigma 1 cm: the mean's error is about 0.7 mm per axis.
  EXPECT_LT((e->T_G_T.translation() - truth.translation()).norm(), 0.004);
  EXPECT_LT(geometry::rotationAngle(e->T_G_T.linear() * truth.linear().transpose()), 0.002);
  EXPECT_NEAR(e->positionSigma(), 0.01 / std::sqrt(204.0), 1e-4);
}

TEST(TargetMap, CommonCovarianceBoundsTheReportedUncertainty) {
  TargetMap map;
  map.addTarget(tag(1));
  const Pose truth = faceDown({1.2, 0.1, 2.5});
  std::mt19937 rng(4);
  for (int k = 0; k < 100; ++k) {
    TargetObservation o = noisyObservation(truth, 0.02, 0.005, rng);
    o.common_covariance = diagonalCovariance(0.015, 0.003);
    o.covariance += o.common_covariance;
    map.observe(tag(1).target_id, o);
  }
  const MapEntry* e = map.find(tag(1).target_id);
  // The shared part of 1.5 cm does not average away: never calibrated at 1 cm.
  EXPECT_GE(e->positionSigma(), 0.015);
  EXPECT_EQ(e->status, TargetStatus::kChained);
}

TEST(TargetMap, RejectsBadObservations) {
  TargetMap map;
  map.addSurveyed(tag(0), faceDown({0, 0, 2.5}));
  map.addTarget(tag(1));
  std::mt19937 rng(5);
  const Pose truth = faceDown({1.2, 0, 2.5});
  EXPECT_EQ(map.observe(tag(7).target_id, noisyObservation(truth, 0.01, 0.01, rng)), ObserveResult::kUnknownTarget);
  EXPECT_EQ(map.observe(tag(0).target_id, noisyObservation(truth, 0.01, 0.01, rng)), ObserveResult::kSurveyed);
  TargetObservation nan = noisyObservation(truth, 0.01, 0.01, rng);
  nan.T_G_T.translation().x() = std::nan("");
  EXPECT_EQ(map.observe(tag(1).target_id, nan), ObserveResult::kNonFinite);
  TargetObservation singular = noisyObservation(truth, 0.01, 0.01, rng);
  singular.covariance.setZero();
  EXPECT_EQ(map.observe(tag(1).target_id, singular), ObserveResult::kNonFinite);
  EXPECT_EQ(map.find(tag(1).target_id)->observation_count, 0);
  EXPECT_EQ(map.find(tag(0).target_id)->T_G_T.translation().x(), 0.0);
}

TEST(TargetMap, DepthRuleAllowsReEstimationOnlyFromShallowerTargets) {
  TargetMap map;
  map.addTarget(tag(1));
  std::mt19937 rng(6);
  const Pose truth = faceDown({1.2, 0, 2.5});
  ASSERT_EQ(map.observe(tag(1).target_id, noisyObservation(truth, 0.01, 0.01, rng, 2)), ObserveResult::kFused);
  EXPECT_EQ(map.find(tag(1).target_id)->depth, 3);
  EXPECT_FALSE(map.accepts(tag(1).target_id, 3));
  EXPECT_EQ(map.observe(tag(1).target_id, noisyObservation(truth, 0.01, 0.01, rng, 3)), ObserveResult::kDepthRejected);
  EXPECT_TRUE(map.accepts(tag(1).target_id, 0));
  EXPECT_EQ(map.observe(tag(1).target_id, noisyObservation(truth, 0.01, 0.01, rng, 0)), ObserveResult::kFused);
  EXPECT_EQ(map.find(tag(1).target_id)->depth, 1);
}

TEST(TargetMap, RejectsOutlierOnceEstablished) {
  TargetMap map;
  map.addTarget(tag(1));
  std::mt19937 rng(7);
  const Pose truth = faceDown({1.2, 0, 2.5});
  for (int k = 0; k < 10; ++k) map.observe(tag(1).target_id, noisyObservation(truth, 0.005, 0.002, rng));
  TargetObservation far = noisyObservation(truth, 0.005, 0.002, rng);
  far.T_G_T.translation().x() += 0.5;
  EXPECT_EQ(map.observe(tag(1).target_id, far), ObserveResult::kOutlier);
  EXPECT_EQ(map.find(tag(1).target_id)->observation_count, 10);
}

TEST(TargetMap, LocalizesWithOwnCalibratedElseBestOtherSource) {
  TargetMap map;
  map.addTarget(tag(1));
  EXPECT_FALSE(map.localizer(tag(1).target_id));
  ExternalEstimate a;
  a.source_id = 11;
  a.status = TargetStatus::kCalibrated;
  a.T_G_T = faceDown({1.0, 0, 2.5});
  a.covariance = diagonalCovariance(0.004, 0.001);
  a.revision = 5;
  ExternalEstimate b = a;
  b.source_id = 12;
  b.T_G_T = faceDown({1.1, 0, 2.5});
  b.covariance = diagonalCovariance(0.002, 0.001);
  ExternalEstimate chained = a;
  chained.source_id = 13;
  chained.status = TargetStatus::kChained;
  chained.covariance = diagonalCovariance(0.0001, 0.0001);
  EXPECT_EQ(map.mergeExternal(tag(1).target_id, a), RecordResult::kStored);
  EXPECT_EQ(map.mergeExternal(tag(1).target_id, b), RecordResult::kStored);
  EXPECT_EQ(map.mergeExternal(tag(1).target_id, chained), RecordResult::kStored);
  EXPECT_EQ(map.mergeExternal(tag(9).target_id, a), RecordResult::kInvalid);
  ExternalEstimate old = a;
  old.revision = 4;
  EXPECT_EQ(map.mergeExternal(tag(1).target_id, old), RecordResult::kNotNewer);
  // a and b disagree (10 cm at a few mm): the fleet's map takes b, of the smaller variance, and flags a.
  auto localizer = map.localizer(tag(1).target_id);
  ASSERT_TRUE(localizer);
  EXPECT_TRUE(localizer->from_fleet);
  EXPECT_EQ(map.fleet().find(tag(1).target_id)->conflicts(), 2);
  EXPECT_NEAR(localizer->T_G_T.translation().x(), 1.1, 1e-12);
  // Own calibrated estimate wins.
  std::mt19937 rng(8);
  const Pose truth = faceDown({1.2, 0, 2.5});
  for (int k = 0; k < 10; ++k) map.observe(tag(1).target_id, noisyObservation(truth, 0.002, 0.001, rng));
  ASSERT_EQ(map.find(tag(1).target_id)->status, TargetStatus::kCalibrated);
  localizer = map.localizer(tag(1).target_id);
  ASSERT_TRUE(localizer);
  EXPECT_FALSE(localizer->from_fleet);
  EXPECT_NEAR(localizer->T_G_T.translation().x(), 1.2, 0.01);
}

}  // namespace
}  // namespace daisy::mapping
