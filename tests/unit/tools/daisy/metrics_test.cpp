#include "metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace daisy::tools {
namespace {

TEST(Metrics, RmsOfKnownValues) {
  EXPECT_NEAR(*rms({3.0, 4.0}), std::sqrt(12.5), 1e-12);
  EXPECT_FALSE(rms({}).has_value());
}

TEST(Metrics, NearestRankPercentile) {
  EXPECT_DOUBLE_EQ(*percentile({4, 1, 3, 2}, 50), 2.0);
  EXPECT_DOUBLE_EQ(*percentile({4, 1, 3, 2}, 99), 4.0);
  EXPECT_DOUBLE_EQ(*percentile({4, 1, 3, 2}, 0), 1.0);
  std::vector<double> hundred;
  for (int i = 1; i <= 100; ++i) hundred.push_back(i);
  EXPECT_DOUBLE_EQ(*percentile(hundred, 99), 99.0);
  EXPECT_FALSE(percentile({}, 50).has_value());
}

TEST(Metrics, YawAndWrapping) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(3.0, Eigen::Vector3d::UnitZ()));
  EXPECT_NEAR(yawOf(q), 3.0, 1e-12);
  EXPECT_NEAR(wrapAngle(3.1 - (-3.1)), 6.2 - 2 * M_PI, 1e-12);
  EXPECT_NEAR(wrapAngle(-M_PI), M_PI, 1e-12);
  // Heading of a vehicle pitched by 10 degrees is still its yaw.
  const Eigen::Quaterniond pitched = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ())) *
                                     Eigen::Quaterniond(Eigen::AngleAxisd(0.17, Eigen::Vector3d::UnitY()));
  EXPECT_NEAR(yawOf(pitched), 0.5, 1e-12);
  EXPECT_NEAR(rotationAngleBetween(pitched, Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()))), 0.17, 1e-12);
}

}  // namespace
}  // namespace daisy::tools
