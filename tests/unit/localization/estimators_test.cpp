// The greenhouse estimators on a synthetic rig with known truth: without noise, the homography's chosen
// candidate, the seed method (cases II and III), the rig estimator and daisy chaining (rig and case IV)
// give the true poses.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <random>

#include "geometry/plane_pose.hpp"
#include "geometry/rotation.hpp"
#include "geometry/target_corners.hpp"
#include "localization/rig_estimator.hpp"
#include "localization/seed_estimator.hpp"
#include "localization/target_chaining.hpp"
#include "localization/target_homography.hpp"

namespace daisy::localization {
namespace {

constexpr double kSize = 0.3;
constexpr double kDistance = 2.0;

Pose pose(const Eigen::Vector3d& t, const Eigen::Quaterniond& q) {
  Pose T = Pose::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = t;
  return T;
}

RigCamera camera(std::uint64_t id, const Pose& T_V_C) {
  CameraCalibration c;
  c.camera_id = id;
  c.vehicle_id = 1;
  c.width_px = 640;
  c.height_px = 480;
  c.fx_px = c.fy_px = 560;
  c.cx_px = 320;
  c.cy_px = 240;
  const Eigen::Quaterniond q(T_V_C.linear());
  c.position_V_C_m = T_V_C.translation();
  c.quaternion_V_C_wxyz = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
  return *checkCamera(c).camera;
}

struct Rig {
  // The shipped aisle's cameras: looking up, tilted 30° fore and aft.
  RigCamera forward =
      camera(1, pose({0.15, 0, 0.5}, Eigen::Quaterniond(0.6830127, -0.1830127, 0.1830127, -0.6830127)));
  RigCamera reverse =
      camera(2, pose({-0.15, 0, 0.5}, Eigen::Quaterniond(0.6830127, -0.1830127, -0.1830127, 0.6830127)));
  Pose T_G_V = pose({0.55, 0.04, 0}, Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ())));
  // Face-down targets 2.5 m up: F* surveyed behind the vehicle, F new ahead of it.
  Pose T_G_Fstar = pose({0, 0, 2.5}, Eigen::Quaterniond(0, 1, 0, 0));
  Pose T_G_F = pose({1.15, 0.05, 2.5}, Eigen::Quaterniond(0, 1, 0, 0) * Eigen::Quaterniond(Eigen::AngleAxisd(
                                                                            0.2, Eigen::Vector3d::UnitZ())));
  std::array<Eigen::Vector3d, 4> corners = geometry::targetCorners(kSize, kSize);

  TargetView view(std::uint64_t id, const RigCamera& c, const Pose& T_G_T) const {
    TargetView v;
    v.target_id = id;
    const Pose T_C_G = (T_G_V * c.T_V_C).inverse();
    for (int k = 0; k < 4; ++k) {
      v.corners_px[k] = (c.K * (T_C_G * (T_G_T * corners[static_cast<std::size_t>(k)]))).hnormalized();
      v.covariances_px2[k] = 0.04 * Eigen::Matrix2d::Identity();
    }
    return v;
  }
};

bool inside(const TargetView& v) {
  for (const auto& p : v.corners_px)
    if (p.x() < 0 || p.y() < 0 || p.x() > 640 || p.y() > 480) return false;
  return true;
}

double distance(const Pose& a, const Pose& b) {
  return (a.translation() - b.translation()).norm() +
         geometry::rotationAngle(a.linear() * b.linear().transpose());
}

TEST(Estimators, TheChosenCandidateGivesTheTrueVehiclePose) {
  const Rig rig;
  const TargetView view = rig.view(10, rig.reverse, rig.T_G_Fstar);
  ASSERT_TRUE(inside(view));
  const TargetHomography h =
      estimateTargetHomography(view, rig.reverse, rig.corners, rig.T_G_Fstar, kDistance, true);
  ASSERT_EQ(h.choice, HomographyChoice::kChosen) << h.detail;
  ASSERT_TRUE(h.G_plane && h.G && h.H);
  const Pose T_G_V =
      vehicleFromReferenceMotion(rig.T_G_Fstar, canonicalReferenceCamera(kDistance),
                                 h.cameraMotion(static_cast<std::size_t>(h.chosen_index)), rig.reverse.T_V_C);
  EXPECT_LT(distance(T_G_V, rig.T_G_V), 1e-9);
  EXPECT_LT(h.candidates[static_cast<std::size_t>(h.chosen_index)].reprojection_error_px, 1e-6);
  EXPECT_GT(h.margin, 0);
}

TEST(Estimators, AnUncalibratedTargetGetsItsPlaneHomographyOnly) {
  const Rig rig;
  const TargetHomography h = estimateTargetHomography(rig.view(11, rig.forward, rig.T_G_F), rig.forward,
                                                      rig.corners, std::nullopt, kDistance, true);
  EXPECT_EQ(h.choice, HomographyChoice::kNotCalibrated);
  EXPECT_TRUE(h.G_plane);
  EXPECT_FALSE(h.G);
  EXPECT_EQ(h.chosen_index, -1);
}

TEST(Estimators, CollinearCornersAreDegenerate) {
  const Rig rig;
  TargetView view = rig.view(10, rig.reverse, rig.T_G_Fstar);
  for (int k = 0; k < 4; ++k) view.corners_px[k] = Eigen::Vector2d(100 + 10 * k, 200 + 5 * k);
  const TargetHomography h =
      estimateTargetHomography(view, rig.reverse, rig.corners, rig.T_G_Fstar, kDistance, true);
  EXPECT_EQ(h.choice, HomographyChoice::kDegenerateCorners);
  EXPECT_STREQ(toString(h.choice), "degenerate_corners");
}

TEST(Estimators, SeedRigAndChainingRecoverTheTruth) {
  const Rig rig;
  const TargetView fstar = rig.view(10, rig.reverse, rig.T_G_Fstar);
  const TargetView f = rig.view(11, rig.forward, rig.T_G_F);
  ASSERT_TRUE(inside(fstar) && inside(f));
  const TargetHomography h =
      estimateTargetHomography(fstar, rig.reverse, rig.corners, rig.T_G_Fstar, kDistance, true);
  const TargetHomography h_f =
      estimateTargetHomography(f, rig.forward, rig.corners, std::nullopt, kDistance, true);

  std::vector<Sighting> sightings(2);
  sightings[0].camera = &rig.reverse;
  sightings[0].view = fstar;
  sightings[0].corners_T = rig.corners;
  sightings[0].localizer = mapping::Localizer{rig.T_G_Fstar, Matrix6::Zero(), 0, false};
  sightings[0].homography = &h;
  sightings[1].camera = &rig.forward;
  sightings[1].view = f;
  sightings[1].corners_T = rig.corners;
  sightings[1].homography = &h_f;
  const std::vector<const Sighting*> localizing = {&sightings[0]};

  const SeedResult seed = seedEstimate(localizing, true, kDistance);
  ASSERT_TRUE(seed.estimate);
  EXPECT_LT(distance(seed.estimate->T_G_V, rig.T_G_V), 1e-8);
  ASSERT_EQ(seed.estimate->sources.size(), 1u);
  EXPECT_EQ(seed.estimate->sources[0].paper_case, 3);  // the reverse camera
  const Eigen::SelfAdjointEigenSolver<Matrix6> eigen(seed.estimate->covariance);
  EXPECT_GT(eigen.eigenvalues().minCoeff(), -1e-15);
  EXPECT_GT(seed.estimate->covariance(0, 0), 0);

  const auto rig_estimate = rigEstimate(localizing, std::nullopt, {true, 2.0});
  ASSERT_TRUE(rig_estimate);
  EXPECT_LT(distance(rig_estimate->T_G_V, rig.T_G_V), 1e-8);

  const TargetPose rig_target = rigTargetPose({&sightings[1]}, rig.corners, rig.T_G_V, std::nullopt, 2.0);
  ASSERT_TRUE(rig_target.T_G_T);
  EXPECT_LT(distance(*rig_target.T_G_T, rig.T_G_F), 1e-8);
  const TargetPose case_iv = caseIVTargetPose(sightings[1], rig.T_G_V, rig.T_G_Fstar,
                                              canonicalReferenceView(rig.corners, rig.forward.K, kDistance));
  ASSERT_TRUE(case_iv.T_G_T) << toString(*case_iv.failure);
  EXPECT_LT(distance(*case_iv.T_G_T, rig.T_G_F), 1e-8);

  const std::vector<std::pair<Estimator, CaseIVMethod>> methods = {
      {Estimator::kRig, CaseIVMethod::kPlaneHomography},
      {Estimator::kSeed, CaseIVMethod::kPlaneHomography},
      {Estimator::kSeed, CaseIVMethod::kVirtualPoints}};
  for (const auto& [estimator, case_iv] : methods) {
    mapping::TargetMap map;
    map.addSurveyed(mapping::TargetInfo{10, "fstar", "apriltag36h11", 0, kSize, kSize}, rig.T_G_Fstar);
    map.addTarget(mapping::TargetInfo{11, "f", "apriltag36h11", 1, kSize, kSize});
    const VehicleEstimate& primary = estimator == Estimator::kRig ? *rig_estimate : *seed.estimate;
    const ChainResult chained = chainTargets(map, sightings, localizing, primary,
                                             [](const std::vector<const Sighting*>&) { return std::nullopt; },
                                             1, {estimator, case_iv, 2.0, kDistance});
    ASSERT_EQ(chained.changed_targets, std::vector<std::uint64_t>({11})) << toString(estimator);
    EXPECT_LT(distance(map.find(11)->T_G_T, rig.T_G_F), 1e-7) << toString(estimator);
    EXPECT_EQ(map.find(11)->depth, 1);
  }
}

TEST(Estimators, TheRigCovarianceCountsATargetsPoseErrorOnceForAllItsCorners) {
  // The localizing target's map pose is off by a draw of its own covariance (σ 1 cm, 0.3°), its corners
  // seen with 0.2 px of noise: the rig pose's NEES over x, y, yaw has mean 3 when its covariance is right
  // (500 trials: 3 ± 0.21 at 95%). Measured 2.86; with the shared error weighted as four independent
  // ones (the covariance before) 7.59.
  const Rig rig;
  Matrix6 sigma_T = Matrix6::Zero();
  sigma_T.diagonal() << 1e-4, 1e-4, 1e-4, std::pow(0.3 * M_PI / 180, 2), std::pow(0.3 * M_PI / 180, 2),
      std::pow(0.3 * M_PI / 180, 2);
  const Eigen::LLT<Matrix6> root(sigma_T);
  std::mt19937 rng(21);
  std::normal_distribution<double> n(0, 1);
  double sum = 0;
  int count = 0;
  for (int trial = 0; trial < 500; ++trial) {
    TargetView v = rig.view(10, rig.reverse, rig.T_G_Fstar);
    for (auto& p : v.corners_px) p += 0.2 * Eigen::Vector2d(n(rng), n(rng));
    mapping::Vector6 z;
    for (int i = 0; i < 6; ++i) z(i) = n(rng);
    Sighting s;
    s.camera = &rig.reverse;
    s.view = v;
    s.corners_T = rig.corners;
    s.localizer = mapping::Localizer{mapping::applyPerturbation(root.matrixL() * z, rig.T_G_Fstar), sigma_T, 0, false};
    const auto estimate = rigEstimate({&s}, rig.T_G_V, {true, 2.0});
    ASSERT_TRUE(estimate);
    const mapping::Vector6 e = mapping::poseDifference(estimate->T_G_V, rig.T_G_V);
    const Eigen::Vector3d e3(e(0), e(1), e(5));
    Eigen::Matrix3d C;
    const int axes[3] = {0, 1, 5};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) C(i, j) = estimate->covariance(axes[i], axes[j]);
    sum += e3.dot(C.ldlt().solve(e3));
    ++count;
  }
  const double mean = sum / count;
  std::printf("rig pose NEES over %d trials: mean %.2f\n", count, mean);
  EXPECT_GT(mean, 3 - 0.5);
  EXPECT_LT(mean, 3 + 0.5);
}

TEST(Estimators, SeedUsesTheDefaultDistanceForAHomographyWithoutOne) {
  const Rig rig;
  Sighting s;
  s.camera = &rig.reverse;
  s.view = rig.view(10, rig.reverse, rig.T_G_Fstar);
  s.corners_T = rig.corners;
  s.localizer = mapping::Localizer{rig.T_G_Fstar, Matrix6::Zero(), 0, false};
  TargetHomography h = estimateTargetHomography(s.view, rig.reverse, rig.corners, rig.T_G_Fstar, kDistance, true);
  h.reference_distance_m = 0;  // a sample that carries no d*: x_h is still t / d* of the default view
  s.homography = &h;
  const SeedResult seed = seedEstimate({&s}, true, kDistance);
  ASSERT_TRUE(seed.estimate);
  EXPECT_LT(distance(seed.estimate->T_G_V, rig.T_G_V), 1e-8);
}

TEST(Estimators, CaseIVRefusesVirtualPointsBehindTheForwardCamera) {
  Rig rig;
  rig.T_G_Fstar.translation() = Eigen::Vector3d(-3, 0, 0.6);  // far behind and barely above the cameras
  Sighting f;
  f.camera = &rig.forward;
  f.view = rig.view(11, rig.forward, rig.T_G_F);
  f.corners_T = rig.corners;
  const TargetPose pose = caseIVTargetPose(f, rig.T_G_V, rig.T_G_Fstar,
                                           canonicalReferenceView(rig.corners, rig.forward.K, kDistance));
  EXPECT_FALSE(pose.T_G_T);
  EXPECT_EQ(pose.failure, ChainEvent::kVirtualPointsBehind);
}

TEST(Estimators, AChainedTargetStartedInTheWrongPlanarPoseBasinFindsTheRightOne) {
  // The map's estimate is the other planar-pose solution (the target mirrored about the line of sight):
  // the fit started there converges to it, the mirrored start of the runner-up to the truth, which fits
  // the corners far better.
  const Rig rig;
  Sighting f;
  f.camera = &rig.forward;
  f.view = rig.view(11, rig.forward, rig.T_G_F);
  f.corners_T = rig.corners;
  ASSERT_TRUE(inside(f.view));
  const Pose T_G_C = rig.T_G_V * rig.forward.T_V_C;
  const Pose mirrored = T_G_C * geometry::mirroredPlanePose(T_G_C.inverse() * rig.T_G_F);
  ASSERT_GT(geometry::rotationAngle(mirrored.linear() * rig.T_G_F.linear().transpose()), 0.1);
  const TargetPose pose = rigTargetPose({&f}, rig.corners, rig.T_G_V, mirrored, 2.0);
  ASSERT_TRUE(pose.T_G_T) << toString(*pose.failure);
  EXPECT_LT(distance(*pose.T_G_T, rig.T_G_F), 1e-6);
}

TEST(Estimators, ASmallFarTargetWhoseTwoPlanarPosesFitAlikeIsAmbiguousAndNotChained) {
  // A 4 cm tag 2.5 m away with 0.5 px corner noise: tilted toward the camera or away from it, its
  // corners move by less than the noise, so no instant can say which.
  const Rig rig;
  Sighting f;
  f.camera = &rig.forward;
  f.corners_T = geometry::targetCorners(0.04, 0.04);
  const Pose T_G_C = rig.T_G_V * rig.forward.T_V_C;
  const Pose T_C_G = T_G_C.inverse();
  for (int k = 0; k < 4; ++k) {
    f.view.corners_px[k] = (rig.forward.K * (T_C_G * (rig.T_G_F * f.corners_T[static_cast<std::size_t>(k)]))).hnormalized();
    f.view.covariances_px2[k] = 0.25 * Eigen::Matrix2d::Identity();
  }
  f.view.target_id = 11;
  const TargetPose pose = rigTargetPose({&f}, f.corners_T, rig.T_G_V, rig.T_G_F, 2.0);
  ASSERT_FALSE(pose.T_G_T);
  EXPECT_EQ(pose.failure, ChainEvent::kAmbiguous);
  EXPECT_STREQ(toString(ChainEvent::kAmbiguous), "ambiguous");
  // The same tag at 0.3 m is not: its runner-up fits far worse.
  f.corners_T = rig.corners;
  f.view = rig.view(11, rig.forward, rig.T_G_F);
  for (auto& c : f.view.covariances_px2) c = 0.25 * Eigen::Matrix2d::Identity();
  EXPECT_TRUE(rigTargetPose({&f}, rig.corners, rig.T_G_V, rig.T_G_F, 2.0).T_G_T);
}

}  // namespace
}  // namespace daisy::localization
