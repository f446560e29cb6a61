#include "geometry/uav_regulation.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "geometry/covariance.hpp"
#include "test_scenes.hpp"

namespace daisy::geometry::uav {
namespace {

using testing::uniform;

/// A mothership scene: the reference object F* level on the ground, a drone's level target F and its
/// desired pose F_d, the a-priori camera I_R and the current camera I, both above and looking down.
/// Targets are in DESIGN.md's frame (z out of the printed face, here up); the paper's frames have z
/// pointing away from the camera that views them (its R*_RF = I), so the relations get T * Rx(π).
struct MothershipScene {
  Eigen::Matrix3d A;
  Points3 s;  // the shared corner layout s_1i = s_2i
  Pose T_G_Fstar, T_G_F, T_G_Fd, T_G_IR, T_G_I;
};

/// The paper's frame of a face-up target: z into the target, away from a camera above it.
Pose paperFrame(const Pose& T_G_target) {
  Pose flip = Pose::Identity();
  flip.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return T_G_target * flip;
}

Pose levelTarget(double x, double y, double z, double yaw) {
  Pose T = Pose::Identity();
  T.linear() = yawRotation(yaw);  // z up: the printed face looks at the sky
  T.translation() << x, y, z;
  return T;
}

Pose downLookingCamera(std::mt19937& rng, double height, double max_tilt) {
  Pose T = Pose::Identity();
  T.linear() = testing::randomRotation(rng, max_tilt) * yawRotation(uniform(rng, -M_PI, M_PI)) *
               Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T.translation() << uniform(rng, -0.5, 0.5), uniform(rng, -0.5, 0.5), height;
  return T;
}

Points2 project(const MothershipScene& scene, const Pose& T_G_C, const Pose& T_G_target) {
  Points2 pixels;
  const Pose T_C_target = T_G_C.inverse() * T_G_target;
  for (const auto& s : scene.s) pixels.push_back(testing::projectPinhole(scene.A, T_C_target * s));
  return pixels;
}

UavImagePoints imagePoints(const MothershipScene& scene) {
  return {project(scene, scene.T_G_I, scene.T_G_F), project(scene, scene.T_G_I, scene.T_G_Fstar),
          project(scene, scene.T_G_IR, scene.T_G_Fd), project(scene, scene.T_G_IR, scene.T_G_Fstar)};
}

bool allInside(const UavImagePoints& p) {
  return testing::insideImage(p.uav_px) && testing::insideImage(p.reference_px) &&
         testing::insideImage(p.desired_px) && testing::insideImage(p.reference_apriori_px);
}

/// Scene extent: target side, camera heights and the drones' horizontal range (m).
struct SceneSize {
  double target = 0.5, apriori_height = 9, current_height_min = 7, current_height_max = 12, spread = 1.5;
  /// Largest turn of F and F_d relative to I_R about the vertical (rad).
  double max_relative_yaw = M_PI;
};

MothershipScene randomScene(std::mt19937& rng, bool at_desired_pose = false, const SceneSize& size = {}) {
  for (;;) {
    MothershipScene scene;
    scene.A << 700, 0, 320, 0, 700, 240, 0, 0, 1;
    scene.s = testing::squareCorners(size.target);
    const double spread = size.spread;
    scene.T_G_Fstar = levelTarget(uniform(rng, -0.5, 0.5), uniform(rng, -0.5, 0.5), 0, uniform(rng, -M_PI, M_PI));
    scene.T_G_Fd = levelTarget(uniform(rng, -spread, spread), uniform(rng, -spread, spread), uniform(rng, 1, 3),
                               uniform(rng, -M_PI, M_PI));
    scene.T_G_F = at_desired_pose ? scene.T_G_Fd
                                  : levelTarget(uniform(rng, -spread, spread), uniform(rng, -spread, spread),
                                                uniform(rng, 1, 3), uniform(rng, -M_PI, M_PI));
    scene.T_G_IR = downLookingCamera(rng, size.apriori_height + uniform(rng, -0.5, 0.5), 0.15);
    const double yaw_IR = yawOf(paperFrame(scene.T_G_IR).linear());  // I_R's heading about the vertical
    if (size.max_relative_yaw < M_PI) {
      const double m = size.max_relative_yaw;
      scene.T_G_Fd.linear() = yawRotation(yaw_IR + uniform(rng, -m, m));
      if (!at_desired_pose) scene.T_G_F.linear() = yawRotation(yaw_IR + uniform(rng, -m, m));
    }
    scene.T_G_I = downLookingCamera(rng, uniform(rng, size.current_height_min, size.current_height_max), 0.3);
    if (allInside(imagePoints(scene))) return scene;
  }
}

TrueRegulationError truthOf(const MothershipScene& scene) {
  const Pose T_IR_G = scene.T_G_IR.inverse();
  // s_1 in the paper's frame: Rx(π)ᵀ s = (x, -y, -z).
  const Eigen::Vector3d s_1(scene.s.front().x(), -scene.s.front().y(), -scene.s.front().z());
  return regulationErrorFromGeometry(T_IR_G * paperFrame(scene.T_G_F), T_IR_G * paperFrame(scene.T_G_Fd),
                                     T_IR_G * paperFrame(scene.T_G_Fstar), s_1, s_1);
}

RegulationError fromImages(const MothershipScene& scene, const UavImagePoints& points) {
  const Eigen::Matrix3d R_star_r = (scene.T_G_IR.inverse() * paperFrame(scene.T_G_Fstar)).linear();
  return regulationErrorFromImages(points, scene.A, R_star_r);
}

TEST(UavRegulation, ErrorsFromImagesEqualThoseFromTheTrueGeometry) {
  std::mt19937 rng(30);
  for (int trial = 0; trial < 500; ++trial) {
    const MothershipScene scene = randomScene(rng);
    const RegulationError e = fromImages(scene, imagePoints(scene));
    ASSERT_TRUE(e.ok()) << e.detail;
    const TrueRegulationError truth = truthOf(scene);
    EXPECT_LT((e.e_v - truth.e_v).norm(), 1e-9) << "trial " << trial;
    EXPECT_LT((e.e_w - truth.e_w).norm(), 1e-9) << "trial " << trial;
    EXPECT_LT((e.R_prime - truth.R_prime).norm(), 1e-9);
    EXPECT_LT((e.R_rd - truth.R_rd).norm(), 1e-9);
  }
}

TEST(UavRegulation, UpdatingOnePointSetEqualsEstimatingEverythingAgain) {
  std::mt19937 rng(33);
  std::normal_distribution<double> noise(0, 0.5);
  for (int trial = 0; trial < 50; ++trial) {
    const MothershipScene scene = randomScene(rng);
    const Eigen::Matrix3d R_star_r = (scene.T_G_IR.inverse() * paperFrame(scene.T_G_Fstar)).linear();
    const UavImagePoints points = imagePoints(scene);
    const UavHomographies base = uavHomographies(points, scene.A, R_star_r);
    ASSERT_TRUE(base.ok()) << base.detail;
    const unsigned sets[] = {kUavPoints, kReferencePoints, kDesiredPoints, kReferenceAprioriPoints};
    for (int set = 0; set < 4; ++set) {
      UavImagePoints moved = points;
      Points2* p[] = {&moved.uav_px, &moved.reference_px, &moved.desired_px, &moved.reference_apriori_px};
      for (auto& q : *p[set]) q += Eigen::Vector2d(noise(rng), noise(rng));
      const UavHomographies updated = updateUavHomographies(base, moved, scene.A, R_star_r, sets[set]);
      const UavHomographies full = uavHomographies(moved, scene.A, R_star_r);
      ASSERT_TRUE(updated.ok() && full.ok());
      const RegulationError a = regulationErrorFromHomographies(updated, moved, scene.A, R_star_r, true);
      const RegulationError b = regulationErrorFromHomographies(full, moved, scene.A, R_star_r, true);
      EXPECT_LT((a.e_v - b.e_v).norm(), 1e-12) << "trial " << trial << " set " << set;
      EXPECT_LT((a.e_w - b.e_w).norm(), 1e-12) << "trial " << trial << " set " << set;
      EXPECT_LT((updated.G - full.G).norm() + (updated.G_rd - full.G_rd).norm() + (updated.G_r - full.G_r).norm(), 1e-12);
    }
  }
}

TEST(UavRegulation, IntermediateQuantitiesMatchTheirDefinitions) {
  std::mt19937 rng(31);
  const MothershipScene scene = randomScene(rng);
  const RegulationError e = fromImages(scene, imagePoints(scene));
  ASSERT_TRUE(e.ok()) << e.detail;
  const Pose T_I_G = scene.T_G_I.inverse(), T_IR_G = scene.T_G_IR.inverse();
  const Eigen::Matrix3d R = (T_I_G * paperFrame(scene.T_G_F)).linear();
  const Eigen::Matrix3d R_star = (T_I_G * paperFrame(scene.T_G_Fstar)).linear();
  EXPECT_LT((e.R - R).norm(), 1e-9);
  EXPECT_LT((e.R_star - R_star).norm(), 1e-9);
  EXPECT_LT((e.R_bar - R * R_star.transpose()).norm(), 1e-9);                 // eq. (11)
  EXPECT_LT((e.R_r - (T_IR_G * scene.T_G_I).linear()).norm(), 1e-9);         // I to I_R
  // Eqs. (25), (27): m'_1 and z'_1 / z_1 of the drone's point 1.
  const Eigen::Vector3d m_bar_1 = T_I_G * (scene.T_G_F * scene.s.front());
  const Eigen::Vector3d m_bar_prime_1 = T_IR_G * (scene.T_G_F * scene.s.front());
  EXPECT_LT((e.m_prime_1 - m_bar_prime_1 / m_bar_prime_1.z()).norm(), 1e-9);
  EXPECT_NEAR(e.depth_ratio_1, m_bar_prime_1.z() / m_bar_1.z(), 1e-9);
  const Eigen::Vector3d m_bar_star_1 = T_I_G * (scene.T_G_Fstar * scene.s.front());
  EXPECT_NEAR(e.alpha_1, m_bar_star_1.z() / m_bar_1.z(), 1e-9);               // α_1 = z*_1 / z_1
}

TEST(UavRegulation, ErrorsVanishAtTheDesiredPoseWhateverTheCameraDoes) {
  std::mt19937 rng(32);
  for (int trial = 0; trial < 300; ++trial) {
    const MothershipScene scene = randomScene(rng, true);
    const RegulationError e = fromImages(scene, imagePoints(scene));
    ASSERT_TRUE(e.ok()) << e.detail;
    EXPECT_LT(e.e_v.norm(), 1e-9) << "trial " << trial;
    EXPECT_LT(e.e_w.norm(), 1e-9) << "trial " << trial;
  }
}

TEST(UavRegulation, WorksWithTheCameraAtTheReferencePose) {
  // G_r is then a pure rotation (here the identity): the normal comes from R*_r alone.
  std::mt19937 rng(35);
  MothershipScene scene = randomScene(rng);
  scene.T_G_I = scene.T_G_IR;
  const RegulationError e = fromImages(scene, imagePoints(scene));
  ASSERT_TRUE(e.ok()) << e.detail;
  const TrueRegulationError truth = truthOf(scene);
  EXPECT_LT((e.e_v - truth.e_v).norm(), 1e-9);
  EXPECT_LT((e.e_w - truth.e_w).norm(), 1e-9);
}

TEST(UavRegulation, ReportsWhichHomographyFailed) {
  std::mt19937 rng(33);
  const MothershipScene scene = randomScene(rng);
  UavImagePoints points = imagePoints(scene);
  points.desired_px[2] = points.desired_px[1];
  const RegulationError e = fromImages(scene, points);
  EXPECT_EQ(e.status, RegulationStatus::kBadHomography);
  EXPECT_EQ(e.detail, "G_rd: two points coincide");
  points = imagePoints(scene);
  points.uav_px.pop_back();
  EXPECT_EQ(fromImages(scene, points).detail, "G: the two point lists differ in length");
}

TEST(UavRegulation, NoiseIsConsistentWithPropagatedCovariance) {
  // All 16 pixels of the four images with σ = 0.5 px; NEES of (e_v, e_ω). Targets of 1.5 m seen from
  // 1.2-5 m span 230-600 px. With 1.2 m targets the mean NEES is about 8% above χ² (2000 trials: 6.47
  // for 6): the first-order model starts to fail as the four-point homographies grow less certain.
  // Eq. (38) with q0 >= 0 jumps where R' or R_rd turns by 180°, so the drones turn at most 150° from I_R.
  std::mt19937 rng(36);
  SceneSize size;
  size.max_relative_yaw = 150 * M_PI / 180;
  size.target = 1.5;
  size.apriori_height = 4.5;
  size.current_height_min = 4.2;
  size.current_height_max = 5.0;
  size.spread = 0.4;
  const double sigma = 0.5;
  const int trials = 400, dim = 6;
  double nees_sum = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const MothershipScene scene = randomScene(rng, false, size);
    const UavImagePoints exact = imagePoints(scene);
    const auto errorsOf = [&](const Eigen::VectorXd& flat) {
      UavImagePoints p = exact;
      Points2* lists[] = {&p.uav_px, &p.reference_px, &p.desired_px, &p.reference_apriori_px};
      for (int l = 0; l < 4; ++l)
        for (int i = 0; i < 4; ++i) (*lists[l])[static_cast<size_t>(i)] = flat.segment<2>(8 * l + 2 * i);
      const RegulationError e = fromImages(scene, p);
      Eigen::VectorXd y(dim);
      y << e.e_v, e.e_w;
      return y;
    };
    Eigen::VectorXd flat(32);
    const Points2* lists[] = {&exact.uav_px, &exact.reference_px, &exact.desired_px, &exact.reference_apriori_px};
    std::normal_distribution<double> noise(0, sigma);
    for (int l = 0; l < 4; ++l)
      for (int i = 0; i < 4; ++i) flat.segment<2>(8 * l + 2 * i) = (*lists[l])[static_cast<size_t>(i)];
    Eigen::VectorXd noisy = flat;
    for (Eigen::Index k = 0; k < noisy.size(); ++k) noisy(k) += noise(rng);
    const TrueRegulationError truth = truthOf(scene);
    Eigen::VectorXd y_true(dim);
    y_true << truth.e_v, truth.e_w;
    const Eigen::VectorXd y = errorsOf(noisy);
    ASSERT_TRUE(y.allFinite());
    const Eigen::MatrixXd P = propagateCovariance(errorsOf, noisy, sigma * sigma * Eigen::MatrixXd::Identity(32, 32));
    const Eigen::VectorXd err = y - y_true;
    nees_sum += err.dot(P.ldlt().solve(err));
  }
  const double nees = nees_sum / trials;
  const auto [lo, hi] = testing::neesBounds95(trials, dim);
  std::printf("UAV regulation error NEES %.3f (95%% bounds %.3f..%.3f, dim %d)\n", nees, lo, hi, dim);
  EXPECT_GT(nees, lo);
  EXPECT_LT(nees, hi);
}

}  // namespace
}  // namespace daisy::geometry::uav
