#include "geometry/greenhouse_cases.hpp"

#include <gtest/gtest.h>

#include <random>

#include "test_scenes.hpp"

namespace daisy::geometry::greenhouse {
namespace {

using testing::uniform;

/// A rig with forward and reverse cameras, a surveyed target F* and a new target F, with exact truth.
struct AisleScene {
  Eigen::Matrix3d A;
  Pose T_V_F, T_V_R;             // forward and reverse cameras on the vehicle
  Pose T_G_Fstar, T_G_F;         // targets, face down
  Pose T_G_V_ref, T_G_V;         // vehicle at the reference instant and now
  Points3 s;                     // shared corner layout
};

Pose camera(double x, double pitch, bool parallel) {
  // Optical axis up, image x to the vehicle's right; `parallel` keeps the paper's xy-plane parallel.
  Eigen::Matrix3d R;
  R.col(0) = -Eigen::Vector3d::UnitY();
  R.col(2) = Eigen::Vector3d::UnitZ();
  R.col(1) = R.col(2).cross(R.col(0));
  Pose T = Pose::Identity();
  T.linear() = parallel ? R : Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).toRotationMatrix() * R;
  T.translation() << x, 0, 0.4;
  return T;
}

Pose hangingTarget(double x, double y, double z, double yaw) {
  Pose T = Pose::Identity();
  T.linear() = yawRotation(yaw) * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T.translation() << x, y, z;
  return T;
}

Pose vehicle(double x, double y, double yaw) {
  Pose T = Pose::Identity();
  T.linear() = yawRotation(yaw);
  T.translation() << x, y, 0;
  return T;
}

AisleScene randomAisle(std::mt19937& rng, bool parallel) {
  AisleScene a;
  a.A << 700, 0, 320, 0, 700, 240, 0, 0, 1;
  a.s = testing::squareCorners(0.3);
  a.T_V_F = camera(0.25, 0.35, parallel);
  a.T_V_R = camera(-0.25, 0.35, parallel);
  a.T_V_R.linear() = yawRotation(M_PI) * a.T_V_R.linear();  // the reverse camera faces backwards
  const double height = 2.5;
  a.T_G_Fstar = hangingTarget(0, 0, height, uniform(rng, -0.2, 0.2));
  a.T_G_F = hangingTarget(parallel ? 1.4 : 2.0, uniform(rng, -0.1, 0.1), parallel ? height + uniform(rng, -0.05, 0.05) : height,
                          uniform(rng, -0.2, 0.2));
  // The forward camera sees F* at the reference instant; now the reverse camera sees F* and the forward F.
  const double along = parallel ? 0.0 : 0.9;
  a.T_G_V_ref = vehicle(-along - 0.25 + uniform(rng, -0.05, 0.05), uniform(rng, -0.05, 0.05), uniform(rng, -0.1, 0.1));
  a.T_G_V = vehicle((parallel ? 0.7 : 1.0) + uniform(rng, -0.05, 0.05), uniform(rng, -0.05, 0.05), uniform(rng, -0.1, 0.1));
  return a;
}

Points2 pixels(const AisleScene& a, const Pose& T_G_C, const Pose& T_G_target) {
  Points2 p;
  for (const auto& s : a.s) p.push_back(testing::projectPinhole(a.A, (T_G_C.inverse() * T_G_target) * s));
  return p;
}

double poseError(const Pose& a, const Pose& b) {
  return (a.matrix() - b.matrix()).norm();
}

TEST(GreenhouseCases, CameraMotionsAndChainedTargetAreExactOnATiltedRig) {
  std::mt19937 rng(40);
  for (int trial = 0; trial < 50; ++trial) {
    const AisleScene a = randomAisle(rng, false);
    const Pose T_G_RF = a.T_G_V_ref * a.T_V_F;
    const Pose T_G_Fcam = a.T_G_V * a.T_V_F, T_G_Rcam = a.T_G_V * a.T_V_R;
    const Points2 p_RF = pixels(a, T_G_RF, a.T_G_Fstar);
    const Points2 p_R = pixels(a, T_G_Rcam, a.T_G_Fstar);
    const Points2 p_F = pixels(a, T_G_Fcam, a.T_G_F);
    ASSERT_TRUE(testing::insideImage(p_RF) && testing::insideImage(p_R) && testing::insideImage(p_F))
        << p_RF[0].transpose() << " | " << p_R[0].transpose() << " | " << p_F[0].transpose();
    // π* in I_RF: normal toward the plane and distance, from the truth (a service has them from the map).
    const Pose T_RF_Fstar = T_G_RF.inverse() * a.T_G_Fstar;
    Eigen::Vector3d n = T_RF_Fstar.linear().col(2);
    double d = n.dot(T_RF_Fstar.translation());
    if (d < 0) {
      n = -n;
      d = -d;
    }
    DecompositionOptions options;
    options.normal_prior = n;
    // Case III, eqs. (30)-(36): the reverse camera's motion from the reference view.
    const CameraMotion motion = cameraMotionFromReference(p_RF, p_R, a.A, a.A, d, options);
    ASSERT_TRUE(motion.ok());
    const Pose T_R_RF_true = T_G_Rcam.inverse() * T_G_RF;
    EXPECT_LT(poseError(motion.T_cur_ref, T_R_RF_true), 1e-9);
    // The vehicle, eq. (37)-(38) frame-correct.
    EXPECT_LT(poseError(vehicleFromCamera(T_G_RF * motion.T_cur_ref.inverse(), a.T_V_R), a.T_G_V), 1e-9);
    // Case IV, eqs. (39)-(46).
    Points3 m_RF;
    for (const auto& s : a.s) m_RF.push_back(T_RF_Fstar * s);
    Points3 m_R;
    for (const auto& m : m_RF) m_R.push_back(motion.T_cur_ref * m);
    const Pose T_F_R = a.T_V_F.inverse() * a.T_V_R;
    const Points3 m_virtual = virtualCoordinates(m_R, T_F_R);
    const Pose T_Fcam_Fstar = T_F_R * motion.T_cur_ref * T_RF_Fstar;
    const ChainedTarget chained = chainTargetFromVirtualPoints(m_virtual, p_F, a.A, a.T_G_Fstar, T_Fcam_Fstar);
    ASSERT_TRUE(chained.ok()) << toString(chained.decomposition.status);
    EXPECT_LT(poseError(chained.T_G_F, a.T_G_F), 1e-9);
  }
}

TEST(GreenhouseCases, PlanarCasesAreExactUnderThePapersAssumption) {
  std::mt19937 rng(41);
  for (int trial = 0; trial < 50; ++trial) {
    const AisleScene a = randomAisle(rng, true);
    const Pose T_G_RF = a.T_G_V_ref * a.T_V_F;
    const Pose T_G_Fcam = a.T_G_V * a.T_V_F, T_G_Rcam = a.T_G_V * a.T_V_R;
    const Points2 p_RF = pixels(a, T_G_RF, a.T_G_Fstar);
    const Points2 p_R = pixels(a, T_G_Rcam, a.T_G_Fstar);
    const Points2 p_F = pixels(a, T_G_Fcam, a.T_G_F);
    ASSERT_TRUE(testing::insideImage(p_RF) && testing::insideImage(p_R) && testing::insideImage(p_F));
    // Case I, eqs. (17), (1), (18)-(19): depth known, R*_RF known.
    const Pose T_RF_Fstar_true = T_G_RF.inverse() * a.T_G_Fstar;
    const double d_star = T_RF_Fstar_true.translation().z();
    const Points3 m_RF = reconstructReferencePoints(p_RF, a.A, d_star);
    const Pose T_RF_Fstar = referenceCameraFromTarget(m_RF, a.s, T_RF_Fstar_true.linear());
    EXPECT_LT(poseError(T_RF_Fstar, T_RF_Fstar_true), 1e-9);
    // Case III under the planar assumption.
    // Started from the rig's extrinsic as if the vehicle had not moved: the reverse camera faces backwards.
    const Pose T_F_R = a.T_V_F.inverse() * a.T_V_R;
    const PoseEstimate planar = planarCameraMotionFromReference(m_RF, p_R, a.A, 1.0, T_F_R);
    ASSERT_TRUE(planar.ok()) << toString(planar.status);
    EXPECT_LT(poseError(planar.T_G_B, T_G_RF.inverse() * T_G_Rcam), 1e-9);
    // Case IV with a level target at unknown height.
    const Pose T_R_RF = planar.T_G_B.inverse();
    Points3 m_R;
    for (const auto& m : m_RF) m_R.push_back(T_R_RF * m);
    const Pose T_Fcam_Fstar = T_F_R * T_R_RF * T_RF_Fstar;
    const PoseEstimate chained = planarChainTarget(virtualCoordinates(m_R, T_F_R), p_F, a.A,
                                                   a.T_G_Fstar * T_Fcam_Fstar.inverse(), T_Fcam_Fstar, a.T_G_Fstar, 1.0);
    ASSERT_TRUE(chained.ok()) << toString(chained.status);
    EXPECT_LT(poseError(chained.T_G_B, a.T_G_F), 1e-9);
  }
}

TEST(GreenhouseCases, DegenerateViewsReportWhy) {
  const Eigen::Matrix3d A = Eigen::Vector3d(700, 700, 1).asDiagonal();
  const Points2 square = {{0, 0}, {100, 0}, {100, 100}, {0, 100}};
  const Points2 collinear = {{0, 0}, {50, 0}, {100, 0}, {0, 100}};
  const CameraMotion motion = cameraMotionFromReference(square, collinear, A, A, 2.0);
  EXPECT_FALSE(motion.ok());
  EXPECT_EQ(motion.homography.status, HomographyStatus::kCollinearPoints);
  const ChainedTarget chained =
      chainTargetFromVirtualPoints({{0, 0, 2}, {0.1, 0, 2}, {0.1, 0.1, 2}}, square, A, Pose::Identity(), Pose::Identity());
  EXPECT_FALSE(chained.ok());
  EXPECT_EQ(chained.homography.status, HomographyStatus::kSizeMismatch);
}

}  // namespace
}  // namespace daisy::geometry::greenhouse
