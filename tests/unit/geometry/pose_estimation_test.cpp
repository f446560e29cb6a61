#include "geometry/pose_estimation.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <limits>
#include <random>

#include "test_scenes.hpp"

namespace daisy::geometry {
namespace {

using testing::uniform;

/// A greenhouse-like rig: a ground vehicle with a forward and a reverse camera tilted up, under level
/// targets hanging face down at 2.3-2.7 m.
struct RigScene {
  Pose T_G_V;
  std::vector<Pose> T_V_C;
  Eigen::Matrix3d K;
  std::vector<Pose> T_G_T;
  double target_size = 0.3;
};

Pose cameraLookingUp(double x_forward, double pitch_from_vertical) {
  // Optical axis up (V z), image x toward the vehicle's right (-y), tilted about V's y axis.
  Eigen::Matrix3d R_V_C;
  R_V_C.col(0) = -Eigen::Vector3d::UnitY();
  R_V_C.col(2) = Eigen::Vector3d::UnitZ();
  R_V_C.col(1) = R_V_C.col(2).cross(R_V_C.col(0));
  Pose T_V_C = Pose::Identity();
  T_V_C.linear() = Eigen::AngleAxisd(pitch_from_vertical, Eigen::Vector3d::UnitY()).toRotationMatrix() * R_V_C;
  T_V_C.translation() << x_forward, 0, 0.5;
  return T_V_C;
}

RigScene randomRigScene(std::mt19937& rng) {
  RigScene scene;
  scene.K << 600, 0, 320, 0, 600, 240, 0, 0, 1;
  scene.T_G_V = Pose::Identity();
  scene.T_G_V.linear() = yawRotation(uniform(rng, -M_PI, M_PI));
  scene.T_G_V.translation() << uniform(rng, -5, 5), uniform(rng, -5, 5), 0;
  scene.T_V_C = {cameraLookingUp(0.2, 0.5), cameraLookingUp(-0.2, -0.5)};
  // One target above each camera's line of sight, slightly off-level in position, face down.
  for (const Pose& T_V_C : scene.T_V_C) {
    const Eigen::Vector3d axis_G = scene.T_G_V.linear() * T_V_C.linear().col(2);
    const Eigen::Vector3d origin_G = scene.T_G_V * T_V_C.translation();
    const double height = uniform(rng, 2.3, 2.7);
    Pose T_G_T = Pose::Identity();
    T_G_T.linear() = yawRotation(uniform(rng, -M_PI, M_PI)) *
                     Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    T_G_T.translation() = origin_G + axis_G * ((height - origin_G.z()) / axis_G.z());
    T_G_T.translation().head<2>() += Eigen::Vector2d(uniform(rng, -0.2, 0.2), uniform(rng, -0.2, 0.2));
    scene.T_G_T.push_back(T_G_T);
  }
  return scene;
}

std::vector<PoseObservation> bodyObservations(const RigScene& scene, double sigma, std::mt19937& rng) {
  std::vector<PoseObservation> observations;
  std::normal_distribution<double> noise(0, sigma);
  for (const Pose& T_V_C : scene.T_V_C) {
    const Pose T_C_G = (scene.T_G_V * T_V_C).inverse();
    for (const Pose& T_G_T : scene.T_G_T) {
      for (const auto& s : testing::squareCorners(scene.target_size)) {
        const Eigen::Vector3d p_G = T_G_T * s;
        const Eigen::Vector3d p_C = T_C_G * p_G;
        if (p_C.z() <= 0) continue;
        const Eigen::Vector2d pixel = testing::projectPinhole(scene.K, p_C);
        if (!testing::insideImage({pixel})) continue;
        PoseObservation o;
        o.K = scene.K;
        o.T_camera = T_V_C;
        o.point = p_G;
        o.pixel_px = pixel + (sigma > 0 ? Eigen::Vector2d(noise(rng), noise(rng)) : Eigen::Vector2d::Zero());
        o.covariance_px = std::max(sigma * sigma, 1e-6) * Eigen::Matrix2d::Identity();
        observations.push_back(o);
      }
    }
  }
  return observations;
}

Pose perturbed(const Pose& T, double translation, double angle, std::mt19937& rng, bool planar) {
  Pose result = T;
  if (planar) {
    result.linear() = yawRotation(uniform(rng, -angle, angle)) * T.linear();
    result.translation() += Eigen::Vector3d(uniform(rng, -translation, translation),
                                            uniform(rng, -translation, translation), 0);
  } else {
    result.linear() = testing::randomRotation(rng, angle) * T.linear();
    result.translation() += translation * testing::randomUnitVector(rng);
  }
  return result;
}

/// (δt, δθ) with T_est = (exp([δθ]x) R, t + δt).
Eigen::Matrix<double, 6, 1> leftError(const Pose& estimate, const Pose& truth) {
  Eigen::Matrix<double, 6, 1> e;
  e << estimate.translation() - truth.translation(), logSO3(estimate.linear() * truth.linear().transpose());
  return e;
}

TEST(PoseEstimation, RecoversTheRigPoseExactlyIn6Dof) {
  std::mt19937 rng(20);
  for (int trial = 0; trial < 100; ++trial) {
    const RigScene scene = randomRigScene(rng);
    const auto observations = bodyObservations(scene, 0, rng);
    ASSERT_GE(observations.size(), 4u);
    const PoseEstimate estimate =
        estimateBodyPose(observations, perturbed(scene.T_G_V, 0.1, 0.1, rng, false), PoseModel::kFull6Dof);
    ASSERT_TRUE(estimate.ok()) << toString(estimate.status);
    EXPECT_LT(leftError(estimate.T_G_B, scene.T_G_V).norm(), 1e-9);
    EXPECT_LT(estimate.rms_px, 1e-6);
  }
}

TEST(PoseEstimation, RecoversAGroundVehicleExactlyIn3Dof) {
  std::mt19937 rng(21);
  for (int trial = 0; trial < 100; ++trial) {
    const RigScene scene = randomRigScene(rng);
    const auto observations = bodyObservations(scene, 0, rng);
    const PoseEstimate estimate =
        estimateBodyPose(observations, perturbed(scene.T_G_V, 0.2, 0.2, rng, true), PoseModel::kPlanar3Dof);
    ASSERT_TRUE(estimate.ok()) << toString(estimate.status);
    EXPECT_LT(leftError(estimate.T_G_B, scene.T_G_V).norm(), 1e-9);
    // The held degrees of freedom have zero covariance.
    EXPECT_EQ(estimate.covariance(2, 2), 0.0);
    EXPECT_EQ(estimate.covariance(3, 3), 0.0);
    EXPECT_EQ(estimate.covariance(4, 4), 0.0);
    EXPECT_GT(estimate.covariance(5, 5), 0.0);
  }
}

TEST(PoseEstimation, PlacesALevelTargetExactlyIn4Dof) {
  std::mt19937 rng(22);
  for (int trial = 0; trial < 100; ++trial) {
    const RigScene scene = randomRigScene(rng);
    // The forward camera is known in G; the first target is unknown.
    const Pose T_G_C = scene.T_G_V * scene.T_V_C[0];
    std::vector<PoseObservation> observations;
    for (const auto& s : testing::squareCorners(scene.target_size)) {
      PoseObservation o;
      o.K = scene.K;
      o.T_camera = T_G_C;
      o.point = s;
      o.pixel_px = testing::projectPinhole(scene.K, T_G_C.inverse() * (scene.T_G_T[0] * s));
      observations.push_back(o);
    }
    Pose initial = scene.T_G_T[0];
    initial.linear() = yawRotation(0.2) * initial.linear();
    initial.translation() += Eigen::Vector3d(0.1, -0.1, 0.1);
    const PoseEstimate estimate = estimateTargetPose(observations, initial, PoseModel::kLevel4Dof);
    ASSERT_TRUE(estimate.ok()) << toString(estimate.status);
    EXPECT_LT(leftError(estimate.T_G_B, scene.T_G_T[0]).norm(), 1e-9);
  }
}

void expectConsistentNees(PoseModel model, const std::vector<int>& dims, unsigned seed) {
  std::mt19937 rng(seed);
  const double sigma = 0.5;
  const int trials = 500;
  double nees_sum = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const RigScene scene = randomRigScene(rng);
    const auto observations = bodyObservations(scene, sigma, rng);
    const bool planar = model == PoseModel::kPlanar3Dof;
    const PoseEstimate estimate = estimateBodyPose(observations, perturbed(scene.T_G_V, 0.05, 0.05, rng, planar), model);
    ASSERT_TRUE(estimate.ok()) << toString(estimate.status);
    const Eigen::Matrix<double, 6, 1> e6 = leftError(estimate.T_G_B, scene.T_G_V);
    const int k = static_cast<int>(dims.size());
    Eigen::VectorXd e(k);
    Eigen::MatrixXd P(k, k);
    for (int i = 0; i < k; ++i) {
      e(i) = e6(dims[static_cast<size_t>(i)]);
      for (int j = 0; j < k; ++j) P(i, j) = estimate.covariance(dims[static_cast<size_t>(i)], dims[static_cast<size_t>(j)]);
    }
    nees_sum += e.dot(P.ldlt().solve(e));
  }
  const double nees = nees_sum / trials;
  const auto [lo, hi] = testing::neesBounds95(trials, static_cast<int>(dims.size()));
  std::printf("rig pose NEES (%zu dof) %.3f (95%% bounds %.3f..%.3f)\n", dims.size(), nees, lo, hi);
  EXPECT_GT(nees, lo);
  EXPECT_LT(nees, hi);
}

TEST(PoseEstimation, NoiseIsConsistentWithCovarianceIn6Dof) {
  expectConsistentNees(PoseModel::kFull6Dof, {0, 1, 2, 3, 4, 5}, 23);
}

TEST(PoseEstimation, NoiseIsConsistentWithCovarianceIn3Dof) { expectConsistentNees(PoseModel::kPlanar3Dof, {0, 1, 5}, 24); }

TEST(PoseEstimation, RejectsTooFewPoints) {
  std::mt19937 rng(25);
  const RigScene scene = randomRigScene(rng);
  auto observations = bodyObservations(scene, 0, rng);
  observations.resize(2);
  EXPECT_EQ(estimateBodyPose(observations, scene.T_G_V, PoseModel::kFull6Dof).status, PoseStatus::kTooFewPoints);
  observations.resize(1);
  EXPECT_EQ(estimateBodyPose(observations, scene.T_G_V, PoseModel::kPlanar3Dof).status, PoseStatus::kTooFewPoints);
  EXPECT_EQ(estimateBodyPose({}, scene.T_G_V, PoseModel::kPlanar3Dof).status, PoseStatus::kTooFewPoints);
}

TEST(PoseEstimation, RejectsNonFiniteInput) {
  std::mt19937 rng(26);
  const RigScene scene = randomRigScene(rng);
  auto observations = bodyObservations(scene, 0, rng);
  observations[1].pixel_px.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(estimateBodyPose(observations, scene.T_G_V, PoseModel::kFull6Dof).status, PoseStatus::kNonFinite);
  observations = bodyObservations(scene, 0, rng);
  Pose bad = scene.T_G_V;
  bad.translation().x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(estimateBodyPose(observations, bad, PoseModel::kFull6Dof).status, PoseStatus::kNonFinite);
}

TEST(PoseEstimation, RejectsPointsBehindTheCamera) {
  std::mt19937 rng(27);
  const RigScene scene = randomRigScene(rng);
  const auto observations = bodyObservations(scene, 0, rng);
  Pose upside_down = scene.T_G_V;
  upside_down.translation().z() = 10;  // above the targets: every point behind the up-looking cameras
  EXPECT_EQ(estimateBodyPose(observations, upside_down, PoseModel::kFull6Dof).status, PoseStatus::kBehindCamera);
}

TEST(PoseEstimation, RejectsPointsThatDoNotFixThePose) {
  std::mt19937 rng(28);
  const RigScene scene = randomRigScene(rng);
  auto observations = bodyObservations(scene, 0, rng);
  for (auto& o : observations) {  // every observation the same corner
    o.point = observations.front().point;
    o.pixel_px = observations.front().pixel_px;
    o.T_camera = observations.front().T_camera;
  }
  EXPECT_EQ(estimateBodyPose(observations, scene.T_G_V, PoseModel::kFull6Dof).status, PoseStatus::kDegenerate);
}

TEST(PoseEstimation, PlanarPoseKeepsYawAndPosition) {
  Pose T = Pose::Identity();
  T.linear() = yawRotation(0.7) * Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T.translation() << 1, 2, 3;
  const Pose planar = planarPose(T);
  EXPECT_NEAR(yawOf(planar.linear()), yawOf(T.linear()), 1e-12);
  EXPECT_NEAR(planar.translation().z(), 0, 1e-12);
  EXPECT_NEAR(planar.translation().x(), 1, 1e-12);
  EXPECT_LT((planar.linear() - yawRotation(yawOf(T.linear()))).norm(), 1e-12);
}

}  // namespace
}  // namespace daisy::geometry
