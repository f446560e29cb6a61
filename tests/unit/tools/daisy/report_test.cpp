#include "report.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "runtime/ids.hpp"
#include "scenario/loader.hpp"
#include "scenario/truth.hpp"

namespace daisy::tools {
namespace {

constexpr std::int64_t kEpoch = 1'700'000'000'000'000'000;

const char* kScenario = R"({
  "name": "report-test",
  "targets": [
    {"id": "s0", "family": "apriltag36h11", "code": 0, "size_m": 0.3, "surveyed": true,
     "pose": {"position": [0, 0, 2.5], "quaternion_wxyz": [0, 1, 0, 0]}},
    {"id": "t1", "family": "apriltag36h11", "code": 1, "size_m": 0.3,
     "pose": {"position": [1, 0, 2.5], "quaternion_wxyz": [0, 1, 0, 0]}},
    {"id": "t2", "family": "apriltag36h11", "code": 2, "size_m": 0.3,
     "pose": {"position": [2, 0, 2.5], "quaternion_wxyz": [0, 1, 0, 0]}},
    {"id": "t3", "family": "apriltag36h11", "code": 3, "size_m": 0.3,
     "pose": {"position": [3, 0, 2.5], "quaternion_wxyz": [0, 1, 0, 0]}}
  ],
  "vehicles": [
    {"id": "r1", "kind": "ground", "cameras": [
       {"id": "r1-fwd", "rate_hz": 10,
        "intrinsics": {"width": 640, "height": 480, "fx": 500, "fy": 500, "cx": 320, "cy": 240},
        "T_V_C": {"position": [0, 0, 0.5], "quaternion_wxyz": [1, 0, 0, 0]}}],
     "trajectory": [{"t": 0, "position": [0, 0, 0], "yaw_deg": 0}, {"t": 10, "position": [10, 0, 0], "yaw_deg": 90}]}
  ]
})";

scenario::Scenario testScenario() {
  const auto loaded = scenario::parseScenario(kScenario, "report-test.json");
  EXPECT_TRUE(loaded.ok()) << loaded.message();
  return *loaded.scenario;
}

std::int64_t stampAt(double t) { return kEpoch + static_cast<std::int64_t>(std::llround(t * 1e9)); }

msg::VehiclePose poseAt(const scenario::Scenario& s, double t, double dx, double dyaw_rad, const std::string& source) {
  const geometry::Pose truth = scenario::vehiclePoseAt(s.vehicles[0], t);
  msg::VehiclePose pose;
  pose.vehicle_id = runtime::stableId("r1");
  pose.source_id = runtime::stableId(source);
  pose.stamp_ns = stampAt(t);
  const Eigen::Vector3d p = truth.translation() + Eigen::Vector3d(dx, 0, 0);
  const Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(dyaw_rad, Eigen::Vector3d::UnitZ())) *
                               Eigen::Quaterniond(truth.linear());
  pose.T_G_V.position_m = {p.x(), p.y(), p.z()};
  pose.T_G_V.quaternion_wxyz = {q.w(), q.x(), q.y(), q.z()};
  pose.sources.push_back({runtime::targetKey("apriltag36h11", 0), runtime::stableId("r1-fwd"), 2});
  return pose;
}

msg::TargetEstimate estimateOf(const std::string& name, std::uint32_t code, double dx, msg::TargetStatus status,
                               std::uint64_t revision) {
  msg::TargetEstimate e;
  e.target_id = runtime::targetKey("apriltag36h11", code);
  e.source_id = runtime::stableId("fusion/r1");
  e.target_name = name;
  e.family = "apriltag36h11";
  e.code = code;
  e.size_m = 0.3;
  e.stamp_ns = kEpoch;
  e.T_G_T.position_m = {static_cast<double>(code) + dx, 0.0, 2.5};
  e.T_G_T.quaternion_wxyz = {0, 1, 0, 0};
  e.status = status;
  e.observation_count = 7;
  e.revision = revision;
  return e;
}

void seeTarget(RunRecorder& recorder, std::uint32_t code, int times) {
  for (int i = 0; i < times; ++i) {
    msg::FrameFeatures f;
    f.camera_id = runtime::stableId("r1-fwd");
    f.vehicle_id = runtime::stableId("r1");
    f.stamp_ns = stampAt(i * 0.1);
    msg::TargetObservation o;
    o.target_id = runtime::targetKey("apriltag36h11", code);
    f.targets.push_back(o);
    recorder.addFeatures(f);
  }
}

struct RunRecorderTest : ::testing::Test {
  scenario::Scenario s = testScenario();
  RunInfo info = [] {
    RunInfo i;
    i.scenario_name = "report-test";
    i.dds = "mixed";
    i.estimator = "rig";
    i.epoch_ns = kEpoch;
    i.domain = 161;
    return i;
  }();
  RunRecorder recorder{s, info};

  void fill() {
    // Rig (primary) 1 cm off, 0.2 deg of yaw off; seed 3 cm off; latency k ms for pose k.
    for (int k = 1; k <= 100; ++k) {
      const double t = k * 0.05;
      const auto rig = poseAt(s, t, 0.01, 0.2 * M_PI / 180.0, "fusion/r1");
      recorder.addPose(rig, recorder.frameWallNs(rig.stamp_ns) + k * 1'000'000);
      const auto seed = poseAt(s, t, -0.03, 0.0, "fusion/r1/seed");
      recorder.addPose(seed, recorder.frameWallNs(seed.stamp_ns) + 2'000'000);
    }
    recorder.addPose(poseAt(s, 1.0, 5.0, 0.0, "someone-else"), kEpoch);
    seeTarget(recorder, 1, 6);
    seeTarget(recorder, 2, 5);
    seeTarget(recorder, 3, 2);
    recorder.addTarget(estimateOf("s0", 0, 0.0, msg::TargetStatus::kSurveyed, 1));
    recorder.addTarget(estimateOf("t1", 1, 0.01, msg::TargetStatus::kCalibrated, 2));
    recorder.addTarget(estimateOf("t1", 1, 1.0, msg::TargetStatus::kChained, 1));  // older: ignored
    recorder.addTarget(estimateOf("t2", 2, 0.05, msg::TargetStatus::kChained, 4));
  }
};

TEST_F(RunRecorderTest, EstimatorFiguresAgainstTruth) {
  fill();
  const auto figures = recorder.vehicleFigures(scenarioTruth(s));
  ASSERT_EQ(figures.size(), 1u);
  const auto& rig = figures[0].estimators.at("rig");
  const auto& seed = figures[0].estimators.at("seed");
  EXPECT_EQ(rig.poses, 100u);
  EXPECT_NEAR(*rig.position_rmse_m, 0.01, 1e-9);
  EXPECT_NEAR(*rig.yaw_rmse_deg, 0.2, 1e-6);
  EXPECT_NEAR(*rig.rotation_rmse_deg, 0.2, 1e-6);
  EXPECT_NEAR(*rig.latency_p50_ms, 50.0, 1e-3);
  EXPECT_NEAR(*rig.latency_p99_ms, 99.0, 1e-3);
  EXPECT_EQ(seed.poses, 100u);
  EXPECT_NEAR(*seed.position_rmse_m, 0.03, 1e-9);
  EXPECT_NEAR(*seed.yaw_rmse_deg, 0.0, 1e-6);
  EXPECT_EQ(figures[0].primary, "rig");
}

TEST_F(RunRecorderTest, TargetFiguresCountChainedTargetsSeenFiveTimes) {
  fill();
  const TargetFigures t = recorder.vehicleFigures(scenarioTruth(s))[0].targets;
  EXPECT_EQ(t.unknown_seen, 3u);
  EXPECT_EQ(t.unknown_seen_5, 2u);
  EXPECT_EQ(t.chained, 2u);
  EXPECT_EQ(t.calibrated, 1u);
  EXPECT_EQ(t.chained_of_seen_5, 2u);
  EXPECT_EQ(t.within_3cm_of_seen_5, 1u);
  EXPECT_NEAR(*t.position_max_m, 0.05, 1e-9);
  EXPECT_TRUE(t.missing.empty());
}

TEST_F(RunRecorderTest, ATargetSeenFiveTimesButNotChainedIsMissing) {
  seeTarget(recorder, 3, 5);
  const TargetFigures t = recorder.vehicleFigures(scenarioTruth(s))[0].targets;
  EXPECT_EQ(t.unknown_seen_5, 1u);
  EXPECT_EQ(t.chained_of_seen_5, 0u);
  EXPECT_EQ(t.missing, std::vector<std::string>{"t3"});
  EXPECT_FALSE(t.position_rmse_m.has_value());
}

TEST_F(RunRecorderTest, ReportHasTheIssuesShape) {
  fill();
  ServiceRecord died{"fusion/r1", 4242, "signal 9 (Killed)", true, 0};
  ServiceRecord fine{"feature/r1-fwd", 4243, "signal 15 (Terminated)", false, 0};
  recorder.setServices({died, fine});
  msg::Heartbeat beat;
  beat.service_id = runtime::stableId("feature/r1-fwd");
  beat.instance_id = 1;
  beat.service_name = "feature/r1-fwd";
  beat.pid = 4243;
  beat.stamp_ns = kEpoch;
  beat.counters = {{"processed.frames", 90}, {"dropped.behind", 3}, {"dropped.malformed_image", 0}};
  recorder.addHeartbeat(beat);

  const nlohmann::json report = recorder.buildReport(scenarioTruth(s));
  EXPECT_EQ(report.at("scenario"), "report-test");
  EXPECT_EQ(report.at("dds"), "mixed");
  ASSERT_EQ(report.at("poses").size(), 100u) << "primary estimator only";
  const auto& pose = report.at("poses")[0];
  EXPECT_NEAR(pose.at("t").get<double>(), 0.05, 1e-9);
  EXPECT_EQ(pose.at("vehicle"), "r1");
  EXPECT_EQ(pose.at("method"), "rig");
  EXPECT_EQ(pose.at("position").size(), 3u);
  EXPECT_EQ(pose.at("quaternion_wxyz").size(), 4u);
  EXPECT_NEAR(pose.at("error_m").get<double>(), 0.01, 1e-9);
  EXPECT_NEAR(pose.at("true_position")[0].get<double>(), 0.05, 1e-9);
  EXPECT_EQ(pose.at("cases"), nlohmann::json::array({2}));

  ASSERT_EQ(report.at("targets").size(), 3u);
  for (const auto& target : report.at("targets")) {
    EXPECT_TRUE(target.contains("position"));
    EXPECT_TRUE(target.contains("quaternion_wxyz"));
    EXPECT_TRUE(target.contains("true_position"));
    EXPECT_EQ(target.at("observations"), 7);
    if (target.at("id") == "t1") {
      EXPECT_EQ(target.at("status"), "calibrated");
      EXPECT_NEAR(target.at("error_m").get<double>(), 0.01, 1e-9);
      EXPECT_EQ(target.at("sightings"), 6);
      EXPECT_EQ(target.at("source"), "r1");
    }
    if (target.at("id") == "s0") {
      EXPECT_EQ(target.at("status"), "surveyed");
    }
  }
  EXPECT_TRUE(report.at("uav").is_array());
  EXPECT_NEAR(report.at("latency_ms").at("p50").get<double>(), 50.0, 1e-3);
  EXPECT_NEAR(report.at("latency_ms").at("p99").get<double>(), 99.0, 1e-3);

  const auto& summary = report.at("summary");
  EXPECT_EQ(summary.at("domain"), 161);
  EXPECT_EQ(summary.at("services_died"), nlohmann::json::array({"fusion/r1"}));
  const auto& vehicle = summary.at("vehicles")[0];
  EXPECT_NEAR(vehicle.at("estimators").at("seed").at("position_rmse_m").get<double>(), 0.03, 1e-9);
  EXPECT_EQ(vehicle.at("targets").at("chained_of_seen_5"), 2);
  const auto& feature = summary.at("services")[1];
  EXPECT_EQ(feature.at("name"), "feature/r1-fwd");
  EXPECT_EQ(feature.at("dropped"), nlohmann::json({{"behind", 3}}));
  EXPECT_EQ(feature.at("counters").at("processed.frames"), 90);

  const std::string text = summaryText(report);
  EXPECT_NE(text.find("rig *"), std::string::npos) << text;
  EXPECT_NE(text.find("1.00 cm"), std::string::npos) << text;
  EXPECT_NE(text.find("died: fusion/r1 (signal 9 (Killed))"), std::string::npos) << text;
  EXPECT_NE(text.find("feature/r1-fwd: behind 3"), std::string::npos) << text;
}

TEST_F(RunRecorderTest, CoastedPosesAreCountedApartWithTheirWorstError) {
  fill();
  for (int k = 1; k <= 10; ++k) {
    auto coasted = poseAt(s, 5.0 + k * 0.05, 0.01 * k, 0.0, "fusion/r1");
    coasted.sources.clear();
    coasted.status = msg::PoseStatus::kCoasted;
    coasted.coasted_s = k * 0.05;
    recorder.addPose(coasted, recorder.frameWallNs(coasted.stamp_ns));
  }
  msg::Heartbeat beat;
  beat.service_id = runtime::stableId("fusion/r1");
  beat.instance_id = 1;
  beat.service_name = "fusion/r1";
  beat.stamp_ns = kEpoch;
  beat.counters = {{"track.started", 1},       {"track.consistent", 98},   {"track.outlier", 1},
                   {"track.reinitialised", 0}, {"track.seed.outlier", 2},  {"track.seed.consistent", 97},
                   {"coasted.poses", 10},      {"coasted.recoveries", 2},  {"coasted.correction_mm_total", 37},
                   {"skipped.uncertain_seed", 3},
                   {"skipped.disagreeing_seed", 4}, {"chain.ambiguous", 5}};
  recorder.addHeartbeat(beat);

  const auto rig = recorder.vehicleFigures(scenarioTruth(s))[0].estimators.at("rig");
  EXPECT_EQ(rig.poses, 100u) << "measured poses only";
  EXPECT_NEAR(*rig.position_rmse_m, 0.01, 1e-9);
  EXPECT_EQ(rig.coasted, 10u);
  EXPECT_NEAR(*rig.coasted_position_max_m, 0.10, 1e-9);
  const nlohmann::json report = recorder.buildReport(scenarioTruth(s));
  ASSERT_EQ(report.at("poses").size(), 110u);
  EXPECT_FALSE(report.at("poses")[0].contains("coasted_s"));
  EXPECT_NEAR(report.at("poses")[109].at("coasted_s").get<double>(), 0.5, 1e-12);
  const std::string text = summaryText(report);
  EXPECT_NE(text.find("      10   10.00 cm"), std::string::npos) << text;
  EXPECT_NE(text.find("fusion/r1: primary 1 gated out, 0 restarts of 100; seed 2 gated out, 0 restarts of 99; "
                      "10 poses coasted, 2 returns to measured (mean correction 18.5 mm); not sure enough to publish: rig 0, seed 3; "
                      "disagreeing with the primary: rig 0, seed 4; ambiguous target observations not chained 5\n"),
            std::string::npos)
      << text;
}

TEST_F(RunRecorderTest, LatencyUsesTheSimulatedClockRate) {
  info.rate = 4.0;
  recorder.setInfo(info);
  EXPECT_EQ(recorder.frameWallNs(stampAt(8.0)), stampAt(2.0));
  EXPECT_NEAR(recorder.scenarioTime(stampAt(8.0)), 8.0, 1e-9);
}

TEST_F(RunRecorderTest, EmptyRunStillReports) {
  const nlohmann::json report = recorder.buildReport(scenarioTruth(s));
  EXPECT_TRUE(report.at("poses").empty());
  EXPECT_TRUE(report.at("latency_ms").at("p50").is_null());
  EXPECT_NE(summaryText(report).find("(no poses)"), std::string::npos);
}

}  // namespace
}  // namespace daisy::tools
