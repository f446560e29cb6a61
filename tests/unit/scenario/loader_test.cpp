#include "scenario/loader.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace daisy::scenario {
namespace {

using Json = nlohmann::ordered_json;

/// A valid scenario with two targets (a tag and a rectangle), one ground vehicle with two cameras and
/// one air vehicle; each test breaks one field.
Json validScenario() {
  return Json::parse(R"({
    "name": "test",
    "targets": [
      {"id": "ref0", "family": "apriltag36h11", "code": 0, "size_m": 0.30,
       "pose": {"position": [0.0, 0.0, 2.5], "quaternion_wxyz": [0, 1, 0, 0]}, "surveyed": true},
      {"id": "red0", "family": "rectangle", "colour": "red", "width_m": 0.30, "height_m": 0.15,
       "pose": {"position": [1.2, 0.0, 2.5], "quaternion_wxyz": [0, 1, 0, 0]}, "surveyed": false}
    ],
    "vehicles": [
      {"id": "wmr1", "kind": "ground",
       "cameras": [
         {"id": "wmr1-fwd", "rate_hz": 30,
          "intrinsics": {"width": 640, "height": 480, "fx": 600, "fy": 600, "cx": 320, "cy": 240,
                         "distortion": [0, 0, 0, 0, 0]},
          "T_V_C": {"position": [0.15, 0, 0.5], "quaternion_wxyz": [0.7071068, 0, 0, -0.7071068]}},
         {"id": "wmr1-rev", "rate_hz": 30,
          "intrinsics": {"width": 640, "height": 480, "fx": 600, "fy": 600, "cx": 320, "cy": 240},
          "T_V_C": {"position": [-0.15, 0, 0.5], "quaternion_wxyz": [0.7071068, 0, 0, 0.7071068]}}],
       "trajectory": [{"t": 0.0, "position": [-0.5, 0, 0], "yaw_deg": 0},
                      {"t": 20.0, "position": [6.0, 0, 0], "yaw_deg": 0}]},
      {"id": "uav1", "kind": "air", "cameras": [],
       "trajectory": [{"t": 0.0, "position": [0, 0, 3], "quaternion_wxyz": [1, 0, 0, 0]},
                      {"t": 5.0, "position": [1, 0, 3], "quaternion_wxyz": [0.7071068, 0, 0, 0.7071068]}],
       "desired_pose": {"position": [2, 0, 3], "quaternion_wxyz": [1, 0, 0, 0]}}
    ],
    "noise": {"intensity_sigma": 3.0, "blur_sigma_px": 0.5, "seed": 7},
    "reference_camera_pose": {"position": [0, 0, 10], "quaternion_wxyz": [0, 1, 0, 0]}
  })");
}

ScenarioLoadResult parse(const Json& json) { return parseScenario(json.dump(), "test.json"); }

/// Expects a failure at exactly `field`, and the message "test.json: <field>: <problem>".
void expectError(const Json& json, const std::string& field, const std::string& problem) {
  const ScenarioLoadResult result = parse(json);
  ASSERT_FALSE(result.ok()) << "expected an error at " << field;
  EXPECT_EQ(result.field, field);
  EXPECT_EQ(result.problem, problem);
  EXPECT_EQ(result.message(), "test.json: " + field + ": " + problem);
}

TEST(ScenarioLoader, AcceptsValidScenario) {
  const ScenarioLoadResult result = parse(validScenario());
  ASSERT_TRUE(result.ok()) << result.message();
  EXPECT_TRUE(result.message().empty());
  const Scenario& s = *result.scenario;
  EXPECT_EQ(s.name, "test");
  ASSERT_EQ(s.targets.size(), 2u);
  EXPECT_EQ(s.targets[0].family, TargetFamily::kAprilTag36h11);
  EXPECT_EQ(s.targets[0].code, 0);
  EXPECT_DOUBLE_EQ(s.targets[0].width_m, 0.30);
  EXPECT_DOUBLE_EQ(s.targets[0].height_m, 0.30);
  EXPECT_TRUE(s.targets[0].surveyed);
  EXPECT_TRUE(s.targets[0].T_G_T.translation().isApprox(Eigen::Vector3d(0, 0, 2.5)));
  EXPECT_TRUE(s.targets[0].T_G_T.linear().isApprox(Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix()));
  EXPECT_EQ(s.targets[1].family, TargetFamily::kRectangle);
  EXPECT_EQ(s.targets[1].colour, Colour::kRed);
  EXPECT_EQ(s.targets[1].code, -1);
  EXPECT_DOUBLE_EQ(s.targets[1].width_m, 0.30);
  EXPECT_DOUBLE_EQ(s.targets[1].height_m, 0.15);
  ASSERT_EQ(s.vehicles.size(), 2u);
  const Vehicle& wmr = s.vehicles[0];
  EXPECT_EQ(wmr.kind, VehicleKind::kGround);
  ASSERT_EQ(wmr.cameras.size(), 2u);
  EXPECT_EQ(wmr.cameras[0].intrinsics.width_px, 640);
  EXPECT_DOUBLE_EQ(wmr.cameras[0].intrinsics.fx, 600);
  EXPECT_DOUBLE_EQ(wmr.cameras[0].rate_hz, 30);
  EXPECT_FALSE(wmr.cameras[1].intrinsics.hasDistortion());
  ASSERT_EQ(wmr.trajectory.size(), 2u);
  EXPECT_DOUBLE_EQ(*wmr.trajectory[1].yaw_rad, 0.0);
  EXPECT_FALSE(wmr.desired_pose.has_value());
  const Vehicle& uav = s.vehicles[1];
  EXPECT_EQ(uav.kind, VehicleKind::kAir);
  ASSERT_TRUE(uav.trajectory[1].q_G_V.has_value());
  EXPECT_NEAR(uav.trajectory[1].q_G_V->norm(), 1.0, 1e-15);  // normalized on load
  ASSERT_TRUE(uav.desired_pose.has_value());
  EXPECT_DOUBLE_EQ(s.noise.intensity_sigma, 3.0);
  EXPECT_DOUBLE_EQ(s.noise.blur_sigma_px, 0.5);
  EXPECT_EQ(s.noise.seed, 7u);
  ASSERT_TRUE(s.reference_camera_pose.has_value());
}

TEST(ScenarioLoader, ConvertsYawDegreesToRadians) {
  Json json = validScenario();
  json["vehicles"][0]["trajectory"][1]["yaw_deg"] = 90;
  const ScenarioLoadResult result = parse(json);
  ASSERT_TRUE(result.ok()) << result.message();
  EXPECT_NEAR(*result.scenario->vehicles[0].trajectory[1].yaw_rad, M_PI / 2, 1e-15);
}

TEST(ScenarioLoader, ReadsWheelOdometryOfAGroundVehicleOnly) {
  Json json = validScenario();
  json["vehicles"][0]["odometry"] = Json{{"linear_sigma_mps", 0.02}, {"seed", 3}};
  const ScenarioLoadResult result = parse(json);
  ASSERT_TRUE(result.ok()) << result.message();
  const auto& odometry = result.scenario->vehicles[0].odometry;
  ASSERT_TRUE(odometry);
  EXPECT_EQ(odometry->linear_sigma_mps, 0.02);
  EXPECT_EQ(odometry->linear_sigma_fraction, WheelOdometry{}.linear_sigma_fraction);  // the default
  EXPECT_EQ(odometry->seed, 3u);
  EXPECT_FALSE(result.scenario->vehicles[1].odometry);

  json["vehicles"][0]["odometry"]["angular_sigma_per_m"] = -0.1;
  expectError(json, "vehicles[0].odometry.angular_sigma_per_m", "must be >= 0");
  json = validScenario();
  json["vehicles"][1]["odometry"] = Json::object();
  expectError(json, "vehicles[1].odometry", "only allowed for a ground vehicle");
}

TEST(ScenarioLoader, LoadsEveryDeployedScenario) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(DAISY_SCENARIO_DIR)) {
    if (entry.path().extension() != ".json") continue;
    ++files;
    const ScenarioLoadResult result = loadScenario(entry.path().string());
    EXPECT_TRUE(result.ok()) << result.message();
  }
  EXPECT_GE(files, 1);
}

// ---- Unknown fields ----

TEST(ScenarioLoader, RejectsUnknownTopLevelField) {
  Json json = validScenario();
  json["colour_of_sky"] = "blue";
  expectError(json, "colour_of_sky", "unknown field");
}

TEST(ScenarioLoader, RejectsUnknownNestedField) {
  Json json = validScenario();
  json["vehicles"][0]["cameras"][1]["intrinsics"]["skew"] = 0;
  expectError(json, "vehicles[0].cameras[1].intrinsics.skew", "unknown field");
}

TEST(ScenarioLoader, RejectsCamelCaseAliasOfAField) {
  // protobuf's JSON parser would accept "sizeM" for size_m; scenario files use the exact names.
  Json json = validScenario();
  json["targets"][0].erase("size_m");
  json["targets"][0]["sizeM"] = 0.3;
  expectError(json, "targets[0].sizeM", "unknown field");
}

// ---- Wrong types ----

TEST(ScenarioLoader, RejectsNumberGivenAsString) {
  Json json = validScenario();
  json["targets"][0]["size_m"] = "0.30";  // protobuf's JSON parser accepts this; we do not
  expectError(json, "targets[0].size_m", "must be a number");
}

TEST(ScenarioLoader, RejectsFractionalInteger) {
  Json json = validScenario();
  json["vehicles"][0]["cameras"][0]["intrinsics"]["width"] = 640.5;
  expectError(json, "vehicles[0].cameras[0].intrinsics.width", "must be an integer");
}

TEST(ScenarioLoader, RejectsObjectWhereArrayExpected) {
  Json json = validScenario();
  json["targets"][1]["pose"]["position"] = Json::object();
  expectError(json, "targets[1].pose.position", "must be an array");
}

TEST(ScenarioLoader, RejectsStringInsideNumberArray) {
  Json json = validScenario();
  json["vehicles"][0]["trajectory"][1]["position"][1] = "0";
  expectError(json, "vehicles[0].trajectory[1].position[1]", "must be a number");
}

TEST(ScenarioLoader, RejectsWrongTypeForBoolAndString) {
  Json json = validScenario();
  json["targets"][0]["surveyed"] = 1;
  expectError(json, "targets[0].surveyed", "must be true or false");
  json = validScenario();
  json["vehicles"][1]["id"] = 3;
  expectError(json, "vehicles[1].id", "must be a string");
}

TEST(ScenarioLoader, RejectsNegativeSeed) {
  Json json = validScenario();
  json["noise"]["seed"] = -1;
  expectError(json, "noise.seed", "must be a non-negative integer");
}

// ---- Quaternions ----

TEST(ScenarioLoader, RejectsNonUnitQuaternion) {
  Json json = validScenario();
  json["targets"][1]["pose"]["quaternion_wxyz"] = {0, 1.000002, 0, 0};
  expectError(json, "targets[1].pose.quaternion_wxyz",
              "must be a unit quaternion within 1e-6 (norm 1.000002)");
}

TEST(ScenarioLoader, AcceptsQuaternionWithinTolerance) {
  Json json = validScenario();
  json["targets"][1]["pose"]["quaternion_wxyz"] = {0, 1.0000005, 0, 0};
  EXPECT_TRUE(parse(json).ok());
}

TEST(ScenarioLoader, RejectsNonUnitQuaternionInCameraMountAndWaypoint) {
  Json json = validScenario();
  json["vehicles"][0]["cameras"][1]["T_V_C"]["quaternion_wxyz"] = {0.7, 0, 0, 0.7};
  expectError(json, "vehicles[0].cameras[1].T_V_C.quaternion_wxyz",
              "must be a unit quaternion within 1e-6 (norm 0.9899494937)");
  json = validScenario();
  json["vehicles"][1]["trajectory"][0]["quaternion_wxyz"] = {2, 0, 0, 0};
  expectError(json, "vehicles[1].trajectory[0].quaternion_wxyz",
              "must be a unit quaternion within 1e-6 (norm 2)");
}

TEST(ScenarioLoader, RejectsQuaternionWithWrongCount) {
  Json json = validScenario();
  json["reference_camera_pose"]["quaternion_wxyz"] = {0, 1, 0};
  expectError(json, "reference_camera_pose.quaternion_wxyz", "must have 4 values (w, x, y, z), has 3");
}

// ---- Sizes and focal lengths ----

TEST(ScenarioLoader, RejectsNonPositiveTagSize) {
  Json json = validScenario();
  json["targets"][0]["size_m"] = 0;
  expectError(json, "targets[0].size_m", "must be > 0");
}

TEST(ScenarioLoader, RejectsNonPositiveRectangleSize) {
  Json json = validScenario();
  json["targets"][1]["height_m"] = -0.15;
  expectError(json, "targets[1].height_m", "must be > 0");
}

TEST(ScenarioLoader, RejectsNonPositiveFocalLength) {
  Json json = validScenario();
  json["vehicles"][0]["cameras"][1]["intrinsics"]["fx"] = 0;
  expectError(json, "vehicles[0].cameras[1].intrinsics.fx", "must be > 0");
  json = validScenario();
  json["vehicles"][0]["cameras"][0]["intrinsics"]["fy"] = -600;
  expectError(json, "vehicles[0].cameras[0].intrinsics.fy", "must be > 0");
}

TEST(ScenarioLoader, RejectsNonPositiveImageSize) {
  Json json = validScenario();
  json["vehicles"][0]["cameras"][0]["intrinsics"]["height"] = 0;
  expectError(json, "vehicles[0].cameras[0].intrinsics.height", "must be > 0");
}

TEST(ScenarioLoader, RejectsDistortionWithWrongCount) {
  Json json = validScenario();
  json["vehicles"][0]["cameras"][0]["intrinsics"]["distortion"] = {0.1, 0};
  expectError(json, "vehicles[0].cameras[0].intrinsics.distortion",
              "must have 5 values (k1, k2, p1, p2, k3), has 2");
}

// ---- Trajectories ----

TEST(ScenarioLoader, RejectsRepeatedWaypointTime) {
  Json json = validScenario();
  json["vehicles"][0]["trajectory"][1]["t"] = 0.0;
  expectError(json, "vehicles[0].trajectory[1].t", "must be greater than the previous waypoint's t (0)");
}

TEST(ScenarioLoader, RejectsDecreasingWaypointTime) {
  Json json = validScenario();
  json["vehicles"][1]["trajectory"][1]["t"] = -1.0;
  expectError(json, "vehicles[1].trajectory[1].t", "must be greater than the previous waypoint's t (0)");
}

TEST(ScenarioLoader, RejectsEmptyTrajectory) {
  Json json = validScenario();
  json["vehicles"][1]["trajectory"] = Json::array();
  expectError(json, "vehicles[1].trajectory", "must have at least one waypoint");
}

TEST(ScenarioLoader, RejectsWaypointWithoutHeading) {
  Json json = validScenario();
  json["vehicles"][0]["trajectory"][0].erase("yaw_deg");
  expectError(json, "vehicles[0].trajectory[0].yaw_deg", "missing (or quaternion_wxyz for an air vehicle)");
}

TEST(ScenarioLoader, RejectsQuaternionWaypointForGroundVehicle) {
  Json json = validScenario();
  json["vehicles"][0]["trajectory"][1].erase("yaw_deg");
  json["vehicles"][0]["trajectory"][1]["quaternion_wxyz"] = {1, 0, 0, 0};
  expectError(json, "vehicles[0].trajectory[1].quaternion_wxyz",
              "not allowed for a ground vehicle (use yaw_deg)");
}

TEST(ScenarioLoader, RejectsMixedYawAndQuaternionWaypoints) {
  Json json = validScenario();
  json["vehicles"][1]["trajectory"][1].erase("quaternion_wxyz");
  json["vehicles"][1]["trajectory"][1]["yaw_deg"] = 10;
  expectError(json, "vehicles[1].trajectory[1]",
              "all waypoints of a trajectory must give yaw_deg, or all quaternion_wxyz");
}

TEST(ScenarioLoader, RejectsGroundVehicleOffTheFloor) {
  Json json = validScenario();
  json["vehicles"][0]["trajectory"][0]["position"][2] = 0.1;
  expectError(json, "vehicles[0].trajectory[0].position[2]",
              "must be 0 for a ground vehicle (its origin is on the floor)");
}

TEST(ScenarioLoader, RejectsDesiredPoseForGroundVehicle) {
  Json json = validScenario();
  json["vehicles"][0]["desired_pose"] = json["vehicles"][1]["desired_pose"];
  expectError(json, "vehicles[0].desired_pose", "only allowed for an air vehicle");
}

// ---- Duplicate ids ----

TEST(ScenarioLoader, RejectsDuplicateTargetId) {
  Json json = validScenario();
  json["targets"][1]["id"] = "ref0";
  expectError(json, "targets[1].id", "duplicate target id \"ref0\"");
}

TEST(ScenarioLoader, RejectsDuplicateVehicleId) {
  Json json = validScenario();
  json["vehicles"][1]["id"] = "wmr1";
  expectError(json, "vehicles[1].id", "duplicate vehicle id \"wmr1\"");
}

TEST(ScenarioLoader, RejectsDuplicateCameraIdAcrossVehicles) {
  Json json = validScenario();
  json["vehicles"][1]["cameras"] = Json::array({json["vehicles"][0]["cameras"][0]});
  expectError(json, "vehicles[1].cameras[0].id", "duplicate camera id \"wmr1-fwd\"");
}

// ---- Missing parts ----

TEST(ScenarioLoader, RejectsCameraWithoutIntrinsics) {
  Json json = validScenario();
  json["vehicles"][0]["cameras"][1].erase("intrinsics");
  expectError(json, "vehicles[0].cameras[1].intrinsics", "missing");
}

TEST(ScenarioLoader, RejectsIntrinsicsWithoutFocalLength) {
  Json json = validScenario();
  json["vehicles"][0]["cameras"][0]["intrinsics"].erase("fy");
  expectError(json, "vehicles[0].cameras[0].intrinsics.fy", "missing");
}

TEST(ScenarioLoader, RejectsCameraWithoutMount) {
  Json json = validScenario();
  json["vehicles"][0]["cameras"][0].erase("T_V_C");
  expectError(json, "vehicles[0].cameras[0].T_V_C", "missing");
}

TEST(ScenarioLoader, RejectsTargetWithoutPose) {
  Json json = validScenario();
  json["targets"][0].erase("pose");
  expectError(json, "targets[0].pose", "missing");
}

// ---- Target families ----

TEST(ScenarioLoader, RejectsUnknownFamilyAndColour) {
  Json json = validScenario();
  json["targets"][0]["family"] = "aruco4x4";
  expectError(json, "targets[0].family", "unknown family \"aruco4x4\" (apriltag36h11 or rectangle)");
  json = validScenario();
  json["targets"][1]["colour"] = "purple";
  expectError(json, "targets[1].colour",
              "unknown colour \"purple\" (red, green, blue, yellow, cyan, magenta, orange)");
}

TEST(ScenarioLoader, RejectsTagCodeOutsideDictionary) {
  Json json = validScenario();
  json["targets"][0]["code"] = 587;
  expectError(json, "targets[0].code", "must be in 0..586");
}

TEST(ScenarioLoader, RejectsFieldsOfTheOtherFamily) {
  Json json = validScenario();
  json["targets"][0]["width_m"] = 0.3;
  expectError(json, "targets[0].width_m", "not allowed for family apriltag36h11 (use size_m)");
  json = validScenario();
  json["targets"][1]["size_m"] = 0.3;
  expectError(json, "targets[1].size_m", "not allowed for family rectangle (use width_m, height_m)");
}

TEST(ScenarioLoader, RejectsUnknownVehicleKind) {
  Json json = validScenario();
  json["vehicles"][1]["kind"] = "boat";
  expectError(json, "vehicles[1].kind", "unknown kind \"boat\" (ground or air)");
}

TEST(ScenarioLoader, RejectsNegativeNoise) {
  Json json = validScenario();
  json["noise"]["blur_sigma_px"] = -1;
  expectError(json, "noise.blur_sigma_px", "must be >= 0");
}

TEST(ScenarioLoader, ReadsTheCameraEffects) {
  Json json = validScenario();
  json["noise"]["exposure_s"] = 0.008;
  json["noise"]["full_well_electrons"] = 3000;
  json["noise"]["jpeg_quality"] = 80;
  json["noise"]["demosaicing"] = "edge_aware";
  const ScenarioLoadResult result = parseScenario(json.dump(), "effects.json");
  ASSERT_TRUE(result.ok()) << result.message();
  EXPECT_DOUBLE_EQ(result.scenario->noise.effects.exposure_s, 0.008);
  EXPECT_DOUBLE_EQ(result.scenario->noise.effects.full_well_electrons, 3000);
  EXPECT_EQ(result.scenario->noise.effects.jpeg_quality, 80);
  EXPECT_EQ(result.scenario->noise.effects.demosaicing, CameraEffects::Demosaicing::kEdgeAware);
  EXPECT_DOUBLE_EQ(result.scenario->noise.effects.vignetting, 0);
}

TEST(ScenarioLoader, RejectsCameraEffectsOutOfRange) {
  Json json = validScenario();
  json["noise"]["vignetting"] = 0.95;
  expectError(json, "noise.vignetting", "must be in 0..0.9");
  json = validScenario();
  json["noise"]["exposure_s"] = 2;
  expectError(json, "noise.exposure_s", "must be in 0..1");
  json = validScenario();
  json["noise"]["jpeg_quality"] = 101;
  expectError(json, "noise.jpeg_quality", "must be in 0..100");
  json = validScenario();
  json["noise"]["demosaicing"] = "bayer";
  expectError(json, "noise.demosaicing", "must be one of none, bilinear, edge_aware");
}

// ---- Files ----

TEST(ScenarioLoader, ReportsJsonSyntaxErrorWithLine) {
  const ScenarioLoadResult result = parseScenario("{\n  \"name\": \"x\",\n  \"targets\": [\n}", "bad.json");
  ASSERT_FALSE(result.ok());
  EXPECT_TRUE(result.field.empty());
  EXPECT_EQ(result.message().rfind("bad.json: invalid JSON: parse error at line 4", 0), 0u)
      << result.message();
}

TEST(ScenarioLoader, ANumberNoDoubleHoldsIsAnErrorNotAnAbort) {
  for (const char* number : {"1e400", "-1e400"}) {
    Json json = validScenario();
    const std::string text = json.dump();
    const std::string key = "\"blur_sigma_px\":";
    const auto at = text.find(key);
    ASSERT_NE(at, std::string::npos);
    const auto end = text.find_first_of(",}", at + key.size());
    const std::string hostile = text.substr(0, at + key.size()) + number + text.substr(end);
    const ScenarioLoadResult result = parseScenario(hostile, "big.json");
    ASSERT_FALSE(result.ok()) << number;
    EXPECT_EQ(result.message().rfind("big.json: invalid JSON: ", 0), 0u) << result.message();
    EXPECT_NE(result.message().find(number), std::string::npos) << result.message();
  }
}

TEST(ScenarioLoader, RejectsRepeatedKey) {
  const ScenarioLoadResult result =
      parseScenario(R"({"name": "a", "targets": [{"id": "x", "id": "y"}]})", "dup.json");
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.message(), "dup.json: invalid JSON: key \"id\" appears twice in one object");
}

TEST(ScenarioLoader, RejectsTopLevelArray) {
  const ScenarioLoadResult result = parseScenario("[1, 2]", "array.json");
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.message(), "array.json: must be an object");
}

TEST(ScenarioLoader, ReportsMissingFile) {
  const ScenarioLoadResult result = loadScenario("/nonexistent/scenario.json");
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.message(), "/nonexistent/scenario.json: cannot open file");
}

TEST(ScenarioLoader, NamesTheFileInErrors) {
  const auto path = std::filesystem::temp_directory_path() / "daisy_loader_test_bad_fx.json";
  Json json = validScenario();
  json["vehicles"][0]["cameras"][1]["intrinsics"]["fx"] = 0;
  std::ofstream(path) << json.dump(2);
  const ScenarioLoadResult result = loadScenario(path.string());
  std::filesystem::remove(path);
  EXPECT_EQ(result.message(), path.string() + ": vehicles[0].cameras[1].intrinsics.fx: must be > 0");
}

}  // namespace
}  // namespace daisy::scenario
