// localization/camera_intake.hpp: the one check of a camera's calibration.
#include "localization/camera_intake.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace daisy::localization {
namespace {

CameraCalibration valid() {
  CameraCalibration c;
  c.camera_id = 7;
  c.vehicle_id = 3;
  c.name = "fwd";
  c.width_px = 640;
  c.height_px = 480;
  c.fx_px = 560;
  c.fy_px = 560;
  c.cx_px = 320;
  c.cy_px = 240;
  c.distortion = {0.1, -0.05, 0, 0, 0};
  c.position_V_C_m = Eigen::Vector3d(0.15, 0, 0.5);
  // Looking up, tilted 30° forward (the shipped aisle's forward camera).
  c.quaternion_V_C_wxyz = Eigen::Vector4d(0.6830127, -0.1830127, 0.1830127, -0.6830127);
  return c;
}

TEST(CameraIntake, AcceptsAValidCalibration) {
  const CameraIntake intake = checkCamera(valid(), 3);
  ASSERT_EQ(intake.decision, CameraDecision::kAccepted);
  const RigCamera& camera = *intake.camera;
  EXPECT_EQ(camera.camera_id, 7u);
  EXPECT_DOUBLE_EQ(camera.K(0, 0), 560);
  EXPECT_DOUBLE_EQ(camera.K(1, 2), 240);
  EXPECT_NEAR((camera.K * camera.K_inv - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
  EXPECT_TRUE(camera.forward);
  EXPECT_DOUBLE_EQ(camera.model.distortion[0], 0.1);
  EXPECT_EQ(runtime::counterName(intake.decision, "camera_info"), "accepted.camera_info");
}

TEST(CameraIntake, ReverseCameraIsCaseIII) {
  CameraCalibration c = valid();
  c.position_V_C_m.x() = -0.15;
  c.quaternion_V_C_wxyz = Eigen::Vector4d(0.6830127, -0.1830127, -0.1830127, 0.6830127);
  EXPECT_FALSE(checkCamera(c).camera->forward);
}

TEST(CameraIntake, IgnoresAnotherVehiclesCamera) {
  const CameraIntake intake = checkCamera(valid(), 4);
  EXPECT_EQ(intake.decision, CameraDecision::kOtherVehicle);
  EXPECT_FALSE(intake.camera);
  EXPECT_EQ(runtime::counterName(intake.decision), "ignored.camera_info_other_vehicle");
}

TEST(CameraIntake, RefusesBadIntrinsics) {
  for (auto broken :
       {+[](CameraCalibration& c) { c.fx_px = NAN; }, +[](CameraCalibration& c) { c.fy_px = 0; },
        +[](CameraCalibration& c) { c.fx_px = -560; }, +[](CameraCalibration& c) { c.width_px = 0; },
        +[](CameraCalibration& c) { c.height_px = 1u << 20; },
        +[](CameraCalibration& c) { c.cx_px = INFINITY; }}) {
    CameraCalibration c = valid();
    broken(c);
    const CameraIntake intake = checkCamera(c);
    EXPECT_EQ(intake.decision, CameraDecision::kInvalidIntrinsics);
    EXPECT_EQ(runtime::counterName(intake.decision), "dropped.camera_info_invalid_intrinsics");
  }
}

TEST(CameraIntake, RefusesDistortionTheFeatureServiceCannotUndo) {
  for (auto broken : {+[](CameraCalibration& c) { c.skew_px = 0.5; },
                      +[](CameraCalibration& c) { c.distortion = {0, 0, 0, 0, 0, 0.01}; },
                      +[](CameraCalibration& c) { c.distortion = {NAN}; }}) {
    CameraCalibration c = valid();
    broken(c);
    EXPECT_EQ(checkCamera(c).decision, CameraDecision::kUnsupportedDistortion);
  }
  CameraCalibration eight_zeros = valid();
  eight_zeros.distortion = {0.1, 0, 0, 0, 0, 0, 0, 0};  // OpenCV's longer vectors with zeros are fine
  EXPECT_EQ(checkCamera(eight_zeros).decision, CameraDecision::kAccepted);
}

TEST(CameraIntake, RefusesABadMounting) {
  CameraCalibration c = valid();
  c.quaternion_V_C_wxyz *= 1.01;
  EXPECT_EQ(checkCamera(c).decision, CameraDecision::kInvalidMounting);
  c = valid();
  c.position_V_C_m.y() = NAN;
  EXPECT_EQ(checkCamera(c).decision, CameraDecision::kInvalidMounting);
  c = valid();
  c.quaternion_V_C_wxyz = Eigen::Vector4d(0.7071, 0, 0, -0.7071);  // four decimals: |q| = 0.99999
  EXPECT_EQ(checkCamera(c).decision, CameraDecision::kInvalidMounting);
}

TEST(CameraIntake, CalibrationOfAModelRoundTrips) {
  geometry::CameraModel model;
  model.width_px = 320;
  model.height_px = 240;
  model.fx = model.fy = 300;
  model.cx = 160;
  model.cy = 120;
  Pose T_V_C = Pose::Identity();
  T_V_C.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  T_V_C.translation() = Eigen::Vector3d(0.1, 0.2, 0.3);
  const CameraIntake intake = checkCamera(calibrationOf(1, 2, "c", model, T_V_C));
  ASSERT_EQ(intake.decision, CameraDecision::kAccepted);
  EXPECT_NEAR((intake.camera->T_V_C.matrix() - T_V_C.matrix()).norm(), 0, 1e-12);
  EXPECT_EQ(intake.camera->model.width_px, 320);
}

}  // namespace
}  // namespace daisy::localization
