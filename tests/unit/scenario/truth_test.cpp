#include "scenario/truth.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace daisy::scenario {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Matrix3d Rz(double yaw) { return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

Vehicle groundVehicle(std::vector<std::pair<double, double>> t_and_yaw_deg) {
  Vehicle v;
  v.id = "v";
  v.kind = VehicleKind::kGround;
  double x = 0;
  for (const auto& [t, yaw_deg] : t_and_yaw_deg) {
    Waypoint w;
    w.t_s = t;
    w.position_G = Eigen::Vector3d(x, 2 * x, 0);
    w.yaw_rad = yaw_deg * kDeg;
    v.trajectory.push_back(w);
    x += 1.0;
  }
  return v;
}

/// The DESIGN.md example: a tag hanging face down 2.5 m up, a camera looking straight up.
Target faceDownTag(const Eigen::Vector3d& position_G, double size_m = 0.30) {
  Target t;
  t.id = "ref0";
  t.family = TargetFamily::kAprilTag36h11;
  t.code = 0;
  t.width_m = t.height_m = size_m;
  t.T_G_T = Pose::Identity();
  t.T_G_T.translation() = position_G;
  t.T_G_T.linear() = Eigen::Quaterniond(0, 1, 0, 0).toRotationMatrix();
  return t;
}

Camera upwardCamera() {
  Camera c;
  c.id = "fwd";
  c.rate_hz = 30;
  c.intrinsics.width_px = 640;
  c.intrinsics.height_px = 480;
  c.intrinsics.fx = c.intrinsics.fy = 600;
  c.intrinsics.cx = 320;
  c.intrinsics.cy = 240;
  c.T_V_C = Pose::Identity();
  c.T_V_C.translation() = Eigen::Vector3d(0.15, 0, 0.5);
  c.T_V_C.linear() = Eigen::Quaterniond(std::sqrt(0.5), 0, 0, -std::sqrt(0.5)).toRotationMatrix();
  return c;
}

TEST(Truth, PositionIsPiecewiseLinear) {
  const Vehicle v = groundVehicle({{0.0, 0}, {2.0, 0}, {3.0, 0}});  // x = 0, 1, 2 at t = 0, 2, 3
  EXPECT_TRUE(vehiclePoseAt(v, 1.0).translation().isApprox(Eigen::Vector3d(0.5, 1.0, 0)));
  EXPECT_TRUE(vehiclePoseAt(v, 2.5).translation().isApprox(Eigen::Vector3d(1.5, 3.0, 0)));
  EXPECT_TRUE(vehiclePoseAt(v, 2.0).translation().isApprox(Eigen::Vector3d(1.0, 2.0, 0)));
}

TEST(Truth, HoldsFirstAndLastWaypointOutsideTrajectory) {
  const Vehicle v = groundVehicle({{1.0, 10}, {2.0, 20}});
  EXPECT_TRUE(vehiclePoseAt(v, -5.0).translation().isApprox(Eigen::Vector3d(0, 0, 0)));
  EXPECT_TRUE(vehiclePoseAt(v, -5.0).linear().isApprox(Rz(10 * kDeg)));
  EXPECT_TRUE(vehiclePoseAt(v, 9.0).translation().isApprox(Eigen::Vector3d(1, 2, 0)));
  EXPECT_TRUE(vehiclePoseAt(v, 9.0).linear().isApprox(Rz(20 * kDeg)));
}

TEST(Truth, SingleWaypointHoldsForever) {
  const Vehicle v = groundVehicle({{0.0, 45}});
  EXPECT_TRUE(vehiclePoseAt(v, 100.0).linear().isApprox(Rz(45 * kDeg)));
}

TEST(Truth, YawIsNotWrappedSmallToLarge) {
  // 3 -> 180 turns +177 degrees: a quarter of the way is 47.25 degrees.
  const Vehicle v = groundVehicle({{0.0, 3}, {4.0, 180}});
  EXPECT_TRUE(vehiclePoseAt(v, 1.0).linear().isApprox(Rz(47.25 * kDeg), 1e-12));
  EXPECT_TRUE(vehiclePoseAt(v, 2.0).linear().isApprox(Rz(91.5 * kDeg), 1e-12));
}

TEST(Truth, YawIsNotWrappedLargeToSmall) {
  // 350 -> 10 turns -340 degrees (the long way): a quarter of the way is 265, not 355.
  const Vehicle v = groundVehicle({{0.0, 350}, {4.0, 10}});
  EXPECT_TRUE(vehiclePoseAt(v, 1.0).linear().isApprox(Rz(265 * kDeg), 1e-12));
  EXPECT_FALSE(vehiclePoseAt(v, 1.0).linear().isApprox(Rz(355 * kDeg), 1e-3));
  EXPECT_TRUE(vehiclePoseAt(v, 2.0).linear().isApprox(Rz(180 * kDeg), 1e-12));
}

TEST(Truth, QuaternionWaypointsAreSlerped) {
  Vehicle v;
  v.kind = VehicleKind::kAir;
  Waypoint a, b;
  a.t_s = 0;
  a.position_G = Eigen::Vector3d(0, 0, 3);
  a.q_G_V = Eigen::Quaterniond::Identity();
  b.t_s = 2;
  b.position_G = Eigen::Vector3d(2, 0, 5);
  b.q_G_V = Eigen::Quaterniond(Eigen::AngleAxisd(90 * kDeg, Eigen::Vector3d::UnitX()));
  v.trajectory = {a, b};
  const Pose T = vehiclePoseAt(v, 0.5);
  EXPECT_TRUE(T.translation().isApprox(Eigen::Vector3d(0.5, 0, 3.5)));
  EXPECT_TRUE(T.linear().isApprox(Eigen::AngleAxisd(22.5 * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix(),
                                  1e-12));
}

TEST(Truth, CameraPoseComposesVehicleAndMount) {
  Vehicle v = groundVehicle({{0.0, 90}});
  const Camera c = upwardCamera();
  const Pose T_G_C = cameraPoseAt(v, c, 0.0);
  EXPECT_TRUE(T_G_C.isApprox(vehiclePoseAt(v, 0.0) * c.T_V_C));
  // Yaw 90: vehicle x is G's y; the camera sits 0.15 m ahead of the vehicle, 0.5 m up.
  EXPECT_TRUE(T_G_C.translation().isApprox(Eigen::Vector3d(0, 0.15, 0.5)));
  // DESIGN.md: the camera looks straight up, image x toward the vehicle's right (G's +x here).
  EXPECT_TRUE(T_G_C.linear().col(2).isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE(T_G_C.linear().col(0).isApprox(Eigen::Vector3d::UnitX()));
}

TEST(Truth, CornerOrderFollowsOpenCVMarkerConvention) {
  Target t = faceDownTag(Eigen::Vector3d::Zero(), 0.4);
  t.height_m = 0.2;  // a rectangle shows which half-size goes where
  const auto s = targetCornersInTarget(t);
  EXPECT_TRUE(s[0].isApprox(Eigen::Vector3d(-0.2, 0.1, 0)));
  EXPECT_TRUE(s[1].isApprox(Eigen::Vector3d(0.2, 0.1, 0)));
  EXPECT_TRUE(s[2].isApprox(Eigen::Vector3d(0.2, -0.1, 0)));
  EXPECT_TRUE(s[3].isApprox(Eigen::Vector3d(-0.2, -0.1, 0)));
  // Clockwise seen from the front (from +z): the signed area in x-right/y-up is negative.
  double area = 0;
  for (int i = 0; i < 4; ++i) area += s[i].x() * s[(i + 1) % 4].y() - s[(i + 1) % 4].x() * s[i].y();
  EXPECT_LT(area, 0);
}

TEST(Truth, CornersInGApplyTargetPose) {
  const Target t = faceDownTag(Eigen::Vector3d(1, 2, 2.5));
  const auto c = targetCornersInG(t);
  // Rotated 180 degrees about x: (x, y, 0) -> (x, -y, 0), then shifted.
  EXPECT_TRUE(c[0].isApprox(Eigen::Vector3d(0.85, 1.85, 2.5)));
  EXPECT_TRUE(c[2].isApprox(Eigen::Vector3d(1.15, 2.15, 2.5)));
}

TEST(Truth, ProjectsCornersExactlyWithPixelCentreConvention) {
  const Camera c = upwardCamera();
  Vehicle v = groundVehicle({{0.0, 0}});
  const Pose T_G_C = cameraPoseAt(v, c, 0.0);
  const Target t = faceDownTag(Eigen::Vector3d(0.15, 0, 2.5));  // straight above the camera, 2 m away
  const TargetInImage seen = projectTarget(c.intrinsics, T_G_C, t, 3);
  EXPECT_EQ(seen.target_index, 3u);
  EXPECT_TRUE(seen.in_front);
  EXPECT_TRUE(seen.facing);
  EXPECT_TRUE(seen.inside_image);
  // 0.30 m at 2 m with f = 600 px is 90 px; centred on the principal point (320, 240).
  EXPECT_NEAR(seen.min_side_px, 90.0, 1e-9);
  const auto corners_G = targetCornersInG(t);
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d p_C = T_G_C.inverse() * corners_G[i];
    const Eigen::Vector3d uvw = c.intrinsics.K() * p_C;
    EXPECT_NEAR(seen.corners_px[i].x(), uvw.x() / uvw.z(), 1e-9);
    EXPECT_NEAR(seen.corners_px[i].y(), uvw.y() / uvw.z(), 1e-9);
    EXPECT_NEAR(std::abs(seen.corners_px[i].x() - 320), 45, 1e-9);
    EXPECT_NEAR(std::abs(seen.corners_px[i].y() - 240), 45, 1e-9);
  }
  // Clockwise on screen (x right, y down): positive shoelace sum; corner 0 is on the image's
  // top-left side because the camera sees the printed face.
  double area = 0;
  for (int i = 0; i < 4; ++i)
    area += seen.corners_px[i].x() * seen.corners_px[(i + 1) % 4].y() -
            seen.corners_px[(i + 1) % 4].x() * seen.corners_px[i].y();
  EXPECT_GT(area, 0);
}

TEST(Truth, FlagsTargetsBehindOrFacingAway) {
  const Camera c = upwardCamera();
  Vehicle v = groundVehicle({{0.0, 0}});
  const Pose T_G_C = cameraPoseAt(v, c, 0.0);
  Target below = faceDownTag(Eigen::Vector3d(0.15, 0, -1.0));
  EXPECT_FALSE(projectTarget(c.intrinsics, T_G_C, below).in_front);
  Target face_up = faceDownTag(Eigen::Vector3d(0.15, 0, 2.5));
  face_up.T_G_T.linear().setIdentity();
  const TargetInImage seen = projectTarget(c.intrinsics, T_G_C, face_up);
  EXPECT_TRUE(seen.in_front);
  EXPECT_FALSE(seen.facing);
}

TEST(Truth, FlagsTargetsPartlyOutsideImage) {
  const Camera c = upwardCamera();
  Vehicle v = groundVehicle({{0.0, 0}});
  const Pose T_G_C = cameraPoseAt(v, c, 0.0);
  // Image x is the vehicle's right (-y in G): 1.1 m to the right at 2 m is 330 px right of centre.
  const TargetInImage seen =
      projectTarget(c.intrinsics, T_G_C, faceDownTag(Eigen::Vector3d(0.15, -1.1, 2.5)));
  EXPECT_TRUE(seen.in_front);
  EXPECT_FALSE(seen.inside_image);
}

TEST(Truth, RejectsCornersWhereDistortionFolds) {
  Camera c = upwardCamera();
  c.intrinsics.distortion = {-0.5, 0, 0, 0, 0};  // r (1 - 0.5 r^2) folds beyond r = 0.816
  Vehicle v = groundVehicle({{0.0, 0}});
  const Pose T_G_C = cameraPoseAt(v, c, 0.0);
  EXPECT_TRUE(projectTarget(c.intrinsics, T_G_C, faceDownTag(Eigen::Vector3d(0.15, 0, 2.5))).in_front);
  // 4 m to the side at 2 m height: r = 2, where the model maps it back near the image centre.
  const TargetInImage folded =
      projectTarget(c.intrinsics, T_G_C, faceDownTag(Eigen::Vector3d(0.15, -4.0, 2.5)));
  EXPECT_FALSE(folded.in_front);
  EXPECT_FALSE(folded.inside_image);
}

TEST(Truth, TruthAtListsWhatEachCameraSees) {
  Scenario s;
  s.name = "t";
  s.targets = {faceDownTag(Eigen::Vector3d(0.15, 0, 2.5)), faceDownTag(Eigen::Vector3d(5.0, 0, 2.5))};
  s.targets[1].id = "far";
  Vehicle v = groundVehicle({{0.0, 0}, {10.0, 0}});  // x from 0 to 1 m
  v.cameras = {upwardCamera()};
  s.vehicles = {v};
  const Truth truth = truthAt(s, 0.0);
  EXPECT_DOUBLE_EQ(truth.t_s, 0.0);
  ASSERT_EQ(truth.targets.size(), 2u);
  EXPECT_EQ(truth.targets[1].target_id, "far");
  EXPECT_TRUE(truth.targets[1].corners_G[0].isApprox(targetCornersInG(s.targets[1])[0]));
  ASSERT_EQ(truth.vehicles.size(), 1u);
  ASSERT_EQ(truth.vehicles[0].cameras.size(), 1u);
  const CameraTruth& cam = truth.vehicles[0].cameras[0];
  EXPECT_EQ(cam.camera_id, "fwd");
  EXPECT_TRUE(cam.T_G_C.isApprox(cameraPoseAt(v, v.cameras[0], 0.0)));
  ASSERT_EQ(cam.targets.size(), 1u);  // "far" is 4.85 m ahead: out of view
  EXPECT_EQ(cam.targets[0].target_id, "ref0");
  EXPECT_EQ(cam.targets[0].target_index, 0u);
  // Half-way the vehicle has moved 0.5 m forward and 1 m to its left (groundVehicle's waypoints). Image
  // y is the vehicle's forward and image x its right, 300 px per metre at 2 m: the tag moves 150 px
  // up and 300 px right.
  const Truth later = truthAt(s, 5.0);
  const auto& c0 = cam.targets[0].corners_px[0];
  const auto& c1 = later.vehicles[0].cameras[0].targets[0].corners_px[0];
  EXPECT_NEAR(c1.x() - c0.x(), 300.0, 1e-9);
  EXPECT_NEAR(c1.y() - c0.y(), -150.0, 1e-9);
}

}  // namespace
}  // namespace daisy::scenario
