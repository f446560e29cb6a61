#include "localization/pose_mixture.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace daisy::localization {
namespace {

Pose poseAt(const Eigen::Vector3d& t, double roll) {
  Pose T = Pose::Identity();
  T.translation() = t;
  T.linear() = Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return T;
}

TEST(PoseMixture, TwoEquallyLikelyCandidatesGiveTheirMidpointAndACovarianceThatSpansBoth) {
  const Matrix6 sigma = 1e-4 * Matrix6::Identity();
  const PoseMixture mix =
      mixPoses({{poseAt({0, 0, 5}, 0.0), sigma, 1.0}, {poseAt({0.2, 0, 5}, 0.04), sigma, 1.0}});
  EXPECT_NEAR(mix.other_weight, 0.5, 1e-12);
  EXPECT_NEAR(mix.T_G_V.translation().x(), 0.1, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(mix.T_G_V.linear()).angle(), 0.02, 1e-9);
  // Each candidate's own covariance plus the spread: (δ/2)² on the axes they differ along.
  EXPECT_NEAR(mix.covariance(0, 0), 1e-4 + 0.1 * 0.1, 1e-9);
  EXPECT_NEAR(mix.covariance(3, 3), 1e-4 + 0.02 * 0.02, 1e-9);
  EXPECT_NEAR(mix.covariance(0, 3), 0.1 * 0.02, 1e-9);
  EXPECT_NEAR(mix.covariance(1, 1), 1e-4, 1e-12);
}

TEST(PoseMixture, AnUnlikelyCandidateLeavesTheLikeliestAsItIs) {
  const Matrix6 sigma = 1e-4 * Matrix6::Identity();
  const Pose best = poseAt({1, 2, 3}, 0.1);
  // 40 more in −2 log likelihood: a weight of e⁻²⁰, below the default cut.
  const PoseMixture mix = mixPoses({{poseAt({1.5, 2, 3}, 0.3), sigma, 45.0}, {best, sigma, 5.0}});
  EXPECT_EQ(mix.other_weight, 0.0);
  EXPECT_LT((mix.T_G_V.matrix() - best.matrix()).norm(), 1e-12);
  EXPECT_LT((mix.covariance - sigma).norm(), 1e-15);
  // 4 more: weight e⁻² ≈ 0.135 against 1, so the other carries 0.119 of the mixture.
  const PoseMixture some = mixPoses({{poseAt({1.5, 2, 3}, 0.1), sigma, 9.0}, {best, sigma, 5.0}});
  EXPECT_NEAR(some.other_weight, std::exp(-2.0) / (1 + std::exp(-2.0)), 1e-12);
  EXPECT_NEAR(some.T_G_V.translation().x(), 1 + 0.5 * some.other_weight, 1e-12);
}

}  // namespace
}  // namespace daisy::localization
