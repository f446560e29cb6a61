#include "geometry/small_cholesky.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <random>

namespace {

using daisy::geometry::SmallCholesky;

template <int N>
Eigen::Matrix<double, N, N> randomSpd(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  Eigen::Matrix<double, N, N> B;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) B(i, j) = normal(rng);
  return B * B.transpose() + 1e-3 * Eigen::Matrix<double, N, N>::Identity();
}

template <int N>
void checkAgainstEigen(std::mt19937& rng) {
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Matrix<double, N, N> A = randomSpd<N>(rng);
    const Eigen::Matrix<double, N, 1> b = Eigen::Matrix<double, N, 1>::Random();
    const SmallCholesky<N> ours(A);
    const Eigen::LLT<Eigen::Matrix<double, N, N>> eigen(A);
    ASSERT_TRUE(ours.ok());
    const double scale = eigen.solve(b).norm();
    EXPECT_LT((ours.solve(b) - eigen.solve(b)).norm(), 1e-9 * scale);
    const Eigen::Matrix<double, N, N> inverse = eigen.solve(Eigen::Matrix<double, N, N>::Identity());
    EXPECT_LT((ours.inverse() - inverse).norm(), 1e-9 * inverse.norm());
    EXPECT_LT((ours.pivots() - eigen.matrixLLT().diagonal().cwiseAbs2()).norm(), 1e-12 * A.norm());
  }
}

TEST(SmallCholesky, SolvesAndInvertsAsEigensLlt) {
  std::mt19937 rng(3);
  checkAgainstEigen<3>(rng);
  checkAgainstEigen<4>(rng);
  checkAgainstEigen<6>(rng);
}

TEST(SmallCholesky, ReadsOnlyTheLowerTriangle) {
  std::mt19937 rng(4);
  Eigen::Matrix<double, 6, 6> A = randomSpd<6>(rng);
  const Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Ones();
  const Eigen::Matrix<double, 6, 1> x = SmallCholesky<6>(A).solve(b);
  A.triangularView<Eigen::StrictlyUpper>().setConstant(1e6);
  EXPECT_LT((SmallCholesky<6>(A).solve(b) - x).norm(), 1e-12 * x.norm());
}

TEST(SmallCholesky, RefusesMatricesThatAreNotPositiveDefinite) {
  Eigen::Matrix3d indefinite = Eigen::Vector3d(1, -1, 1).asDiagonal();
  EXPECT_FALSE(SmallCholesky<3>(indefinite).ok());
  EXPECT_FALSE(SmallCholesky<3>(Eigen::Matrix3d::Zero()).ok());
  Eigen::Matrix3d nan = Eigen::Matrix3d::Identity();
  nan(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(SmallCholesky<3>(nan).ok());
  Eigen::Matrix3d infinite = Eigen::Matrix3d::Identity();
  infinite(2, 2) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(SmallCholesky<3>(infinite).ok());
}

}  // namespace
