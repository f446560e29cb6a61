#include "mapping/fused_map.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cstring>
#include <random>

#include "map_test_support.hpp"

namespace daisy::mapping {
namespace {

using testing::diagonalCovariance;
using testing::faceDown;

/// A random symmetric positive-definite covariance with position sigmas about `sigma_t` m and rotation
/// sigmas about `sigma_r` rad, correlated.
Matrix6 randomCovariance(double sigma_t, double sigma_r, std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  Matrix6 A;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) A(r, c) = n(rng) * (r < 3 ? sigma_t : sigma_r) * 0.5;
  return A * A.transpose() + diagonalCovariance(sigma_t, sigma_r);
}

Vector6 sample(const Matrix6& P, std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  Vector6 z;
  for (int k = 0; k < 6; ++k) z(k) = n(rng);
  return Eigen::LLT<Matrix6>(P).matrixL() * z;
}

ExternalEstimate record(std::uint64_t source, const Pose& T, const Matrix6& P, std::uint64_t revision = 1,
                        TargetStatus status = TargetStatus::kCalibrated) {
  ExternalEstimate e;
  e.source_id = source;
  e.status = status;
  e.T_G_T = T;
  e.covariance = P;
  e.observation_count = 7;
  e.revision = revision;
  e.stamp_ns = 1000 + static_cast<std::int64_t>(revision);
  return e;
}

bool bitwiseEqual(const FusedTarget& a, const FusedTarget& b) {
  return a.status == b.status && std::memcmp(a.T_G_T.data(), b.T_G_T.data(), sizeof(double) * 16) == 0 &&
         std::memcmp(a.covariance.data(), b.covariance.data(), sizeof(double) * 36) == 0 && a.roles == b.roles &&
         a.digest == b.digest;
}

TEST(FusedMap, TheSameRecordsInAnyOrderGiveTheSameMapBitForBit) {
  std::mt19937 rng(3);
  std::vector<std::pair<std::uint64_t, ExternalEstimate>> records;
  for (std::uint64_t target = 1; target <= 20; ++target) {
    const Pose truth = faceDown({0.7 * static_cast<double>(target), 0.1, 2.5});
    for (std::uint64_t source = 100; source < 105; ++source) {
      // Several revisions per source, two of them with the same revision and stamp but other content.
      for (std::uint64_t revision = 1; revision <= 3; ++revision) {
        const Matrix6 P = randomCovariance(0.004, 0.003, rng);
        records.emplace_back(target, record(source, applyPerturbation(sample(P, rng), truth), P, revision));
      }
      const Matrix6 P = randomCovariance(0.004, 0.003, rng);
      records.emplace_back(target, record(source, applyPerturbation(sample(P, rng), truth), P, 3));
    }
    // A conflicting source and a chained one.
    records.emplace_back(target, record(200, faceDown({0.7 * static_cast<double>(target) + 0.2, 0.1, 2.5}),
                                        diagonalCovariance(0.002, 0.002)));
    records.emplace_back(target, record(201, truth, diagonalCovariance(0.01, 0.01), 1, TargetStatus::kChained));
  }
  FusedMap reference;
  for (const auto& [target, r] : records) reference.insert(target, r);
  EXPECT_EQ(reference.recordCount(), 20u * 7u);
  EXPECT_GE(reference.conflictCount(), 20u);
  for (int trial = 0; trial < 10; ++trial) {
    std::shuffle(records.begin(), records.end(), rng);
    FusedMap map;
    for (const auto& [target, r] : records) map.insert(target, r);
    ASSERT_EQ(map.digest(), reference.digest()) << "trial " << trial;
    ASSERT_EQ(map.targets().size(), reference.targets().size());
    for (const auto& [id, t] : reference.targets()) EXPECT_TRUE(bitwiseEqual(*map.find(id), t)) << id;
  }
}

TEST(FusedMap, AnOlderRecordNeverReplacesANewerOne) {
  FusedMap map;
  const Pose T = faceDown({1, 0, 2.5});
  EXPECT_EQ(map.insert(1, record(10, T, diagonalCovariance(0.003, 0.002), 4)), RecordResult::kStored);
  EXPECT_EQ(map.insert(1, record(10, faceDown({2, 0, 2.5}), diagonalCovariance(0.003, 0.002), 3)),
            RecordResult::kNotNewer);
  EXPECT_EQ(map.insert(1, record(10, T, diagonalCovariance(0.003, 0.002), 4)), RecordResult::kNotNewer);
  EXPECT_NEAR(map.find(1)->T_G_T.translation().x(), 1.0, 1e-12);
  EXPECT_EQ(map.recordCount(), 1u);
}

TEST(FusedMap, RefusesRecordsThatAreNotFiniteOrWhoseCovarianceIsNotPositiveDefinite) {
  FusedMap map;
  Pose nan_pose = faceDown({1, 0, 2.5});
  nan_pose.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(map.insert(1, record(10, nan_pose, diagonalCovariance(0.003, 0.002))), RecordResult::kInvalid);
  Matrix6 singular = diagonalCovariance(0.003, 0.002);
  singular(2, 2) = 0;
  EXPECT_EQ(map.insert(1, record(10, faceDown({1, 0, 2.5}), singular)), RecordResult::kInvalid);
  Matrix6 negative = diagonalCovariance(0.003, 0.002);
  negative(4, 4) = -1e-6;
  EXPECT_EQ(map.insert(1, record(10, faceDown({1, 0, 2.5}), negative)), RecordResult::kInvalid);
  EXPECT_EQ(map.insert(1, record(10, faceDown({1, 0, 2.5}), Matrix6::Zero(), 1, TargetStatus::kUnknown)),
            RecordResult::kInvalid);
  EXPECT_EQ(map.recordCount(), 0u);
  EXPECT_EQ(map.find(1), nullptr);
}

TEST(FusedMap, AnEstimateThatFailsTheGateIsFlaggedAndNotAveragedIn) {
  FusedMap map;
  const Matrix6 P = diagonalCovariance(0.003, 0.002);
  map.insert(1, record(10, faceDown({1.000, 0, 2.5}), P));
  map.insert(1, record(11, faceDown({1.002, 0, 2.5}), P));
  map.insert(1, record(12, faceDown({0.999, 0, 2.5}), P));
  // 12 cm off and the most confident of all: still the odd one out.
  map.insert(1, record(13, faceDown({1.12, 0, 2.5}), diagonalCovariance(0.001, 0.001)));
  const FusedTarget* t = map.find(1);
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->status, TargetStatus::kCalibrated);
  EXPECT_EQ(t->conflicts(), 1);
  EXPECT_EQ(map.conflictCount(), 1u);
  const std::vector<std::pair<std::uint64_t, RecordRole>> roles = {
      {10, RecordRole::kFused}, {11, RecordRole::kFused}, {12, RecordRole::kFused}, {13, RecordRole::kConflict}};
  EXPECT_EQ(t->roles, roles);
  EXPECT_NEAR(t->T_G_T.translation().x(), 1.0003, 0.0005);
  // The same estimates as a tie (one against one): the smaller variance is taken, the other flagged.
  FusedMap pair;
  pair.insert(1, record(10, faceDown({1.000, 0, 2.5}), P));
  pair.insert(1, record(13, faceDown({1.12, 0, 2.5}), diagonalCovariance(0.001, 0.001)));
  EXPECT_NEAR(pair.find(1)->T_G_T.translation().x(), 1.12, 1e-12);
  EXPECT_EQ(pair.find(1)->conflicts(), 1);
}

TEST(FusedMap, SurveyedTargetsAreNeverOverwrittenByEstimates) {
  FusedMap map;
  const Pose survey = faceDown({1, 0, 2.5});
  map.insert(1, record(10, survey, Matrix6::Zero(), 1, TargetStatus::kSurveyed));
  map.insert(1, record(11, faceDown({1.001, 0, 2.5}), diagonalCovariance(0.003, 0.002)));
  map.insert(1, record(12, faceDown({1.05, 0, 2.5}), diagonalCovariance(0.003, 0.002)));
  map.insert(1, record(13, survey, Matrix6::Zero(), 1, TargetStatus::kSurveyed));
  const FusedTarget* t = map.find(1);
  EXPECT_EQ(t->status, TargetStatus::kSurveyed);
  EXPECT_TRUE(t->T_G_T.isApprox(survey, 0));
  EXPECT_EQ(t->covariance, Matrix6::Zero());
  const std::vector<std::pair<std::uint64_t, RecordRole>> roles = {
      {10, RecordRole::kFused}, {11, RecordRole::kHeld}, {12, RecordRole::kConflict}, {13, RecordRole::kFused}};
  EXPECT_EQ(t->roles, roles);
  // Another site's survey of the same target: the smallest source id's stands, the other is a conflict.
  map.insert(1, record(5, faceDown({1.2, 0, 2.5}), Matrix6::Zero(), 1, TargetStatus::kSurveyed));
  EXPECT_NEAR(map.find(1)->T_G_T.translation().x(), 1.2, 1e-12);
  EXPECT_EQ(map.find(1)->conflicts(), 4);  // the surveys 10 and 13, and both estimates
}

TEST(FusedMap, ABetterSingleEstimateIsNotDilutedByAPoorOne) {
  FusedMap map;
  const Matrix6 good = diagonalCovariance(0.001, 0.001);
  map.insert(1, record(10, faceDown({1, 0, 2.5}), good));
  map.insert(1, record(11, faceDown({1.01, 0, 2.5}), diagonalCovariance(0.02, 0.02)));
  EXPECT_EQ(map.find(1)->covariance, good);
  EXPECT_NEAR(map.find(1)->T_G_T.translation().x(), 1.0, 1e-12);
}

/// Two robots chained from the same parent share its error: an information sum would claim a covariance
/// half of what the truth supports; the fused map's must stay consistent (NEES within χ²(6)'s band).
TEST(FusedMap, EstimatesSharingAParentsErrorAreNotCountedTwice) {
  std::mt19937 rng(11);
  const Pose truth = faceDown({2, 1, 2.5});
  const Matrix6 common = diagonalCovariance(0.004, 0.003);  // the shared parent's
  const int trials = 2000, sources = 3;
  double nees = 0, nees_information_sum = 0;
  for (int k = 0; k < trials; ++k) {
    const Vector6 shared = sample(common, rng);
    FusedMap map;
    Matrix6 information = Matrix6::Zero();
    for (int s = 0; s < sources; ++s) {
      const Matrix6 own = randomCovariance(0.002, 0.001, rng);
      const Matrix6 P = common + own;
      map.insert(1, record(10 + static_cast<std::uint64_t>(s), applyPerturbation(shared + sample(own, rng), truth), P));
      information += P.inverse();
    }
    const FusedTarget* t = map.find(1);
    ASSERT_EQ(t->conflicts(), 0) << "trial " << k;  // p of a gate failure: 1e-3 per record
    const Vector6 d = poseDifference(t->T_G_T, truth);
    nees += d.dot(t->covariance.ldlt().solve(d));
    nees_information_sum += d.dot(information * d);
  }
  nees /= trials;
  nees_information_sum /= trials;
  // Mean NEES of 2000 draws of χ²(6): 6 ± 0.24 at 99.9%; above that the covariance claims too much.
  EXPECT_LT(nees, 6.3) << "fused map";
  EXPECT_GT(nees_information_sum, 7.0) << "an information sum would be this optimistic";
  std::printf("mean NEES over %d trials: fused map %.2f, information sum %.2f (6 is consistent)\n", trials, nees,
              nees_information_sum);
}

TEST(FusedMap, DigestChangesWithAnyRecord) {
  FusedMap map;
  map.insert(1, record(10, faceDown({1, 0, 2.5}), diagonalCovariance(0.003, 0.002)));
  const std::uint64_t before = map.digest();
  map.insert(2, record(10, faceDown({2, 0, 2.5}), diagonalCovariance(0.003, 0.002)));
  const std::uint64_t two = map.digest();
  EXPECT_NE(before, two);
  map.insert(2, record(10, faceDown({2.000001, 0, 2.5}), diagonalCovariance(0.003, 0.002), 2));
  EXPECT_NE(map.digest(), two);
  EXPECT_EQ(digestToHex(0x1234abcdULL), "000000001234abcd");
}

}  // namespace
}  // namespace daisy::mapping
