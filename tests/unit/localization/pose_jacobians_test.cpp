// localization/pose_jacobians.hpp against numeric differentiation.
#include "localization/pose_jacobians.hpp"

#include <gtest/gtest.h>

#include <random>

#include "geometry/rotation.hpp"
#include "mapping/target_map.hpp"

namespace daisy::localization {
namespace {

Pose randomPose(std::mt19937& rng, double spread) {
  std::normal_distribution<double> n(0, 1);
  Pose T = Pose::Identity();
  T.linear() = geometry::expSO3(Eigen::Vector3d(n(rng), n(rng), n(rng)) * 0.5);
  T.translation() = spread * Eigen::Vector3d(n(rng), n(rng), n(rng));
  return T;
}

Eigen::Matrix3d intrinsics() {
  Eigen::Matrix3d K;
  K << 600, 0.5, 320, 0, 580, 240, 0, 0, 1;
  return K;
}

TEST(PoseJacobians, ProjectionJacobianMatchesNumericDifferentiation) {
  const Eigen::Matrix3d K = intrinsics();
  const Eigen::Vector3d p(0.3, -0.2, 2.0);
  const Eigen::Matrix<double, 2, 3> J = projectionJacobian(K, p);
  const double h = 1e-6;
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d dp = Eigen::Vector3d::Zero();
    dp(i) = h;
    const Eigen::Vector2d numeric = ((K * (p + dp)).hnormalized() - (K * (p - dp)).hnormalized()) / (2 * h);
    EXPECT_NEAR((J.col(i) - numeric).norm(), 0.0, 1e-6) << "column " << i;
  }
}

TEST(PoseJacobians, ComposeJacobianCarriesALeftPerturbationThroughAComposition) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Pose T_G_A = randomPose(rng, 2.0), T_A_X = randomPose(rng, 1.0);
    const Pose T_G_X = T_G_A * T_A_X;
    const Matrix6 J = composeJacobian(T_G_A, T_G_X);
    const double h = 1e-6;
    for (int i = 0; i < 6; ++i) {
      mapping::Vector6 delta = mapping::Vector6::Zero();
      delta(i) = h;
      const mapping::Vector6 plus =
          mapping::poseDifference(mapping::applyPerturbation(delta, T_G_A) * T_A_X, T_G_X);
      const mapping::Vector6 minus =
          mapping::poseDifference(mapping::applyPerturbation(-delta, T_G_A) * T_A_X, T_G_X);
      EXPECT_NEAR((J.col(i) - (plus - minus) / (2 * h)).norm(), 0.0, 1e-6)
          << "trial " << trial << " column " << i;
    }
  }
}

TEST(PoseJacobians, CameraFromTargetJacobianCarriesTheViewsPerturbationIntoTheCamerasPose) {
  std::mt19937 rng(4);
  for (int trial = 0; trial < 20; ++trial) {
    const Pose T_G_T = randomPose(rng, 3.0), T_C_T = randomPose(rng, 9.0);  // a reference object 9 m away
    const Pose T_G_C = T_G_T * T_C_T.inverse();
    const Matrix6 J = cameraFromTargetJacobian(T_G_C, T_C_T);
    const double h = 1e-6;
    for (int i = 0; i < 6; ++i) {
      mapping::Vector6 delta = mapping::Vector6::Zero();
      delta(i) = h;
      const auto seen = [&](const mapping::Vector6& d) {
        return mapping::poseDifference(T_G_T * mapping::applyPerturbation(d, T_C_T).inverse(), T_G_C);
      };
      EXPECT_NEAR((J.col(i) - (seen(delta) - seen(-delta)) / (2 * h)).norm(), 0.0, 1e-6)
          << "trial " << trial << " column " << i;
    }
  }
}

TEST(PoseJacobians, CameraToWorldJacobianTurnsAPerturbationInTheCameraIntoG) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const Pose T_G_C = randomPose(rng, 3.0), T_C_X = randomPose(rng, 5.0);
    const Matrix6 J = cameraToWorldJacobian(T_G_C);
    const double h = 1e-6;
    for (int i = 0; i < 6; ++i) {
      mapping::Vector6 delta = mapping::Vector6::Zero();
      delta(i) = h;
      const auto seen = [&](const mapping::Vector6& d) {
        return mapping::poseDifference(T_G_C * mapping::applyPerturbation(d, T_C_X), T_G_C * T_C_X);
      };
      EXPECT_NEAR((J.col(i) - (seen(delta) - seen(-delta)) / (2 * h)).norm(), 0.0, 1e-6)
          << "trial " << trial << " column " << i;
    }
  }
}

TEST(PoseJacobians, TargetPixelCovarianceIsTheTargetPoseCovarianceThroughTheProjection) {
  // J Σ Jᵀ with J the numeric derivative of the corner's pixel with respect to a left perturbation of T_G_T.
  const Eigen::Matrix3d K = intrinsics();
  Pose T_G_T = Pose::Identity();
  T_G_T.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();  // face down
  T_G_T.translation() = Eigen::Vector3d(1.0, 0.2, 2.5);
  Pose T_G_C = Pose::Identity();
  T_G_C.linear() = geometry::expSO3(Eigen::Vector3d(0.1, -0.05, 0.3));  // looking up at the target
  T_G_C.translation() = Eigen::Vector3d(0.9, 0.1, 0.5);
  const Pose T_C_G = T_G_C.inverse();
  const Eigen::Vector3d s(-0.15, 0.15, 0);
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Random();
  const Matrix6 covariance = 1e-5 * A * A.transpose();
  auto pixel = [&](const Pose& T) -> Eigen::Vector2d { return (K * (T_C_G * (T * s))).hnormalized(); };
  Eigen::Matrix<double, 2, 6> J;
  const double h = 1e-7;
  for (int i = 0; i < 6; ++i) {
    mapping::Vector6 delta = mapping::Vector6::Zero();
    delta(i) = h;
    J.col(i) =
        (pixel(mapping::applyPerturbation(delta, T_G_T)) - pixel(mapping::applyPerturbation(-delta, T_G_T))) /
        (2 * h);
  }
  const Eigen::Matrix2d expected = J * covariance * J.transpose();
  const Eigen::Matrix2d actual = targetPixelCovariance(covariance, T_G_T, s, T_C_G, K);
  EXPECT_NEAR((actual - expected).norm() / expected.norm(), 0.0, 1e-5) << "actual\n"
                                                                       << actual << "\nexpected\n"
                                                                       << expected;
}

TEST(PoseJacobians, TargetPixelCovarianceIsZeroBehindTheCameraOrWithoutUncertainty) {
  const Eigen::Matrix3d K = intrinsics();
  Pose T_G_T = Pose::Identity();
  T_G_T.translation() = Eigen::Vector3d(0, 0, -1);  // behind a camera at the origin looking along +z
  const Matrix6 covariance = 1e-4 * Matrix6::Identity();
  EXPECT_TRUE(
      targetPixelCovariance(covariance, T_G_T, Eigen::Vector3d::Zero(), Pose::Identity(), K).isZero(0));
  T_G_T.translation() = Eigen::Vector3d(0, 0, 2);
  EXPECT_TRUE(
      targetPixelCovariance(Matrix6::Zero(), T_G_T, Eigen::Vector3d::Zero(), Pose::Identity(), K).isZero(0));
}

TEST(PoseJacobians, PlanarCovarianceKeepsXYAndYawOnly) {
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Random();
  const Matrix6 M = A * A.transpose();
  const Matrix6 P = planarCovariance(M);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      const bool free = (i == 0 || i == 1 || i == 5) && (j == 0 || j == 1 || j == 5);
      EXPECT_EQ(P(i, j), free ? M(i, j) : 0.0) << i << "," << j;
    }
}

}  // namespace
}  // namespace daisy::localization
