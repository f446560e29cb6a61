// localization/gated_mean.hpp: the information-weighted mean and its χ² gate.
#include "localization/gated_mean.hpp"

#include <gtest/gtest.h>

#include "geometry/pose_estimation.hpp"
#include "geometry/rotation.hpp"
#include "planar_poses.hpp"

namespace daisy::localization {
namespace {

using testing::planarCovarianceOf;
using testing::planarPoseAt;

TEST(GatedMean, WeighsEstimatesByTheirInformation) {
  // x = 0 with σ 1 cm and x = 0.05 with σ 2 cm: weights 4 : 1, mean 0.01, variance 1 / (1/σ1² + 1/σ2²).
  const std::vector<PoseWithCovariance> estimates = {
      {planarPoseAt(0, 0, 0), planarCovarianceOf(0.01, 0.01)},
      {planarPoseAt(0.05, 0, 0), planarCovarianceOf(0.02, 0.01)}};
  const GatedMean mean = gatedMean(estimates, true);
  ASSERT_TRUE(mean.valid());
  EXPECT_NEAR(mean.T.translation().x(), 0.01, 1e-9);
  EXPECT_NEAR(mean.covariance(0, 0), 1.0 / (1e4 + 2.5e3), 1e-12);
  EXPECT_NEAR(mean.covariance(5, 5), 0.5e-4, 1e-12);
  EXPECT_EQ(mean.kept, std::vector<bool>({true, true}));
}

TEST(GatedMean, AveragesYawOnTheManifold) {
  const std::vector<PoseWithCovariance> estimates = {
      {planarPoseAt(1, 2, 0.1), planarCovarianceOf(0.01, 0.01)},
      {planarPoseAt(1, 2, 0.3), planarCovarianceOf(0.01, 0.01)}};
  const GatedMean mean = gatedMean(estimates, true);
  EXPECT_NEAR(geometry::yawOf(mean.T.linear()), 0.2, 1e-9);
  EXPECT_NEAR(mean.T.translation().y(), 2.0, 1e-9);
}

TEST(GatedMean, DropsTheOneEstimateBeyondTheGate) {
  // Three agree within their σ, the fourth is 20 σ off (a wrong decomposition candidate).
  std::vector<PoseWithCovariance> estimates;
  for (double x : {0.0, 0.002, -0.002})
    estimates.push_back({planarPoseAt(x, 0, 0), planarCovarianceOf(0.01, 0.01)});
  estimates.push_back({planarPoseAt(0.2, 0, 0), planarCovarianceOf(0.01, 0.01)});
  const GatedMean mean = gatedMean(estimates, true);
  EXPECT_EQ(mean.kept, std::vector<bool>({true, true, true, false}));
  EXPECT_NEAR(mean.T.translation().x(), 0.0, 1e-9);
  EXPECT_NEAR(mean.covariance(0, 0), 1e-4 / 3, 1e-12);
}

TEST(GatedMean, KeepsAnOutlierWithinTheGate) {
  // d² of the farthest one is below χ²₃(99.9%) = 16.27: nothing dropped.
  std::vector<PoseWithCovariance> estimates;
  for (double x : {0.0, 0.01, 0.03})
    estimates.push_back({planarPoseAt(x, 0, 0), planarCovarianceOf(0.01, 0.01)});
  EXPECT_EQ(gatedMean(estimates, true).kept, std::vector<bool>({true, true, true}));
}

TEST(GatedMean, TwoEstimatesThatDisagreeAreBothKept) {
  const std::vector<PoseWithCovariance> estimates = {{planarPoseAt(0, 0, 0), planarCovarianceOf(0.01, 0.01)},
                                                     {planarPoseAt(1, 0, 0), planarCovarianceOf(0.01, 0.01)}};
  const GatedMean mean = gatedMean(estimates, true);
  EXPECT_EQ(mean.kept, std::vector<bool>({true, true}));
  EXPECT_NEAR(mean.T.translation().x(), 0.5, 1e-9);
}

TEST(GatedMean, PlanarMeanStaysOnTheFloorWithAPlanarCovariance) {
  const std::vector<PoseWithCovariance> estimates = {{planarPoseAt(0, 0, 0), planarCovarianceOf(0.01, 0.01)}};
  const GatedMean mean = gatedMean(estimates, true);
  EXPECT_NEAR(mean.T.translation().z(), 0.0, 1e-15);
  for (int i : {2, 3, 4})
    for (int j = 0; j < 6; ++j) {
      EXPECT_EQ(mean.covariance(i, j), 0.0);
      EXPECT_EQ(mean.covariance(j, i), 0.0);
    }
}

TEST(GatedMean, SixDofMeanUsesEveryDegreeOfFreedom) {
  Pose a = Pose::Identity(), b = Pose::Identity();
  a.translation() = Eigen::Vector3d(0, 0, 1.0);
  b.translation() = Eigen::Vector3d(0, 0, 1.1);
  b.linear() = geometry::expSO3(Eigen::Vector3d(0.02, 0, 0));
  const Matrix6 C = 1e-4 * Matrix6::Identity();
  const GatedMean mean = gatedMean({{a, C}, {b, C}}, false);
  EXPECT_NEAR(mean.T.translation().z(), 1.05, 1e-9);
  EXPECT_NEAR(geometry::logSO3(mean.T.linear()).x(), 0.01, 1e-9);
  EXPECT_NEAR(mean.covariance(2, 2), 0.5e-4, 1e-12);
}

TEST(GatedMean, NoEstimateGivesNoMean) { EXPECT_FALSE(gatedMean({}, true).valid()); }

TEST(GatedMean, DisagreementIsTheDistanceInTheSummedCovariance) {
  const PoseWithCovariance a{testing::planarPoseAt(0, 0, 0), testing::planarCovarianceOf(0.03, 0.01)};
  const PoseWithCovariance b{testing::planarPoseAt(0.12, 0, 0), testing::planarCovarianceOf(0.04, 0.01)};
  // 12 cm apart in σ² 9e-4 + 16e-4: d² = 0.0144 / 0.0025 = 5.76.
  EXPECT_NEAR(disagreement(a, b, true), 5.76, 1e-6);
  EXPECT_NEAR(disagreement(b, a, true), 5.76, 1e-6);
  const PoseWithCovariance far{testing::planarPoseAt(0.25, 0, 0), testing::planarCovarianceOf(0.04, 0.01)};
  EXPECT_GT(disagreement(a, far, true), kChi2Gate3Dof);
}

}  // namespace
}  // namespace daisy::localization
