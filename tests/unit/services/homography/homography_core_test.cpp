// HomographyCore against synthetic views (exact corners from known poses): the chosen candidate gives
// back the true camera pose, G_plane and G map the right points, and bad input gives statuses.
#include "homography/homography_core.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "geometry/homography_decomposition.hpp"
#include "geometry/rotation.hpp"
#include "geometry/target_corners.hpp"
#include "homography_test_support.hpp"
#include "localization/site.hpp"
#include "runtime/ids.hpp"
#include "runtime/pose_message.hpp"

namespace daisy::services::homography {
namespace {

using geometry::expSO3;
using geometry::yawRotation;
using localization::CameraDecision;
using localization::SiteTarget;
using testing::cameraInTarget;
using testing::intrinsicMatrix;
using testing::process;
using testing::processFrame;
using testing::setCamera;
using testing::setTarget;

constexpr std::uint64_t kVehicleId = 0x1234;
constexpr std::uint64_t kCameraId = 0x55;
constexpr double kDRef = 2.0;

Pose makePose(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Pose T = Pose::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

/// Face down (rotated 180 deg about x) at `position`, turned by `yaw` about G's z.
Pose overheadTarget(const Eigen::Vector3d& position, double yaw) {
  return makePose(yawRotation(yaw) * Eigen::Vector3d(1, -1, -1).asDiagonal(), position);
}

SiteTarget siteTarget(const std::string& name, scenario::TargetFamily family, std::uint32_t code, double width,
                      double height, std::optional<Pose> surveyed) {
  SiteTarget t;
  t.info.name = name;
  t.info.family = localization::familyName(family);
  t.info.code = code;
  t.info.target_id = localization::targetId(family, code);
  t.info.width_m = width;
  t.info.height_m = height;
  t.corners_T = geometry::targetCorners(width, height);
  t.surveyed_T_G_T = surveyed;
  return t;
}

SiteTarget squareTarget(std::uint32_t code, double size, std::optional<Pose> surveyed) {
  return siteTarget("tag" + std::to_string(code), scenario::TargetFamily::kAprilTag36h11, code, size, size, surveyed);
}

SiteTarget rectangleTarget(std::uint32_t colour, double width, double height, std::optional<Pose> surveyed) {
  return siteTarget("rect" + std::to_string(colour), scenario::TargetFamily::kRectangle, colour, width, height, surveyed);
}

/// The greenhouse aisle's forward camera: 0.5 m up, looking up and tilted forward.
Pose forwardCameraMount() {
  const Eigen::Quaterniond q(0.6830127, -0.1830127, 0.1830127, -0.6830127);
  return makePose(q.normalized().toRotationMatrix(), Eigen::Vector3d(0.15, 0, 0.5));
}

msg::CameraInfo cameraInfo(const Pose& T_V_C, std::uint64_t camera_id = kCameraId) {
  msg::CameraInfo info;
  info.camera_id = camera_id;
  info.vehicle_id = kVehicleId;
  info.camera_name = "cam";
  info.stamp_ns = 1;
  info.width_px = 640;
  info.height_px = 480;
  info.fx_px = 560;
  info.fy_px = 565;
  info.cx_px = 321;
  info.cy_px = 239;
  info.T_V_C = runtime::toMessage(T_V_C);
  return info;
}

/// Exact pixels of `target` (at T_G_T) seen by a camera at T_G_C with K.
msg::TargetObservation observe(const SiteTarget& target, const Pose& T_G_T, const Pose& T_G_C,
                               const Eigen::Matrix3d& K) {
  msg::TargetObservation o;
  o.target_id = target.info.target_id;
  o.family = target.info.family;
  o.code = target.info.code;
  const Pose T_C_T = T_G_C.inverse() * T_G_T;
  for (std::size_t i = 0; i < 4; ++i) {
    const Eigen::Vector3d p = K * (T_C_T * target.corners_T[i]);
    o.corners_px[2 * i] = p.x() / p.z();
    o.corners_px[2 * i + 1] = p.y() / p.z();
    o.corner_covariance_px2[4 * i] = o.corner_covariance_px2[4 * i + 3] = 0.01;
  }
  return o;
}

bool inFront(const SiteTarget& target, const Pose& T_G_T, const Pose& T_G_C) {
  const Pose T_C_T = T_G_C.inverse() * T_G_T;
  for (const auto& s : target.corners_T)
    if ((T_C_T * s).z() < 0.2) return false;
  // On the printed side: the camera centre has z > 0 in the target frame.
  return (T_G_T.inverse() * T_G_C.translation()).z() > 0;
}

msg::FrameFeatures frame(std::int64_t stamp_ns, std::vector<msg::TargetObservation> targets,
                         std::uint64_t camera_id = kCameraId) {
  msg::FrameFeatures f;
  f.camera_id = camera_id;
  f.vehicle_id = kVehicleId;
  f.stamp_ns = stamp_ns;
  f.sequence_number = static_cast<std::uint64_t>(stamp_ns);
  f.targets = std::move(targets);
  return f;
}

HomographyCoreOptions options(bool ground) {
  HomographyCoreOptions o;
  o.vehicle_id = kVehicleId;
  o.ground_vehicle = ground;
  o.reference_distance_m = kDRef;
  return o;
}

Eigen::Matrix3d matrix(const std::array<double, 9>& a) {
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(a.data());
}

double rotationError(const Pose& a, const Pose& b) {
  return geometry::rotationAngle(a.linear().transpose() * b.linear());
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

struct Site {
  Pose T_G_tag0 = overheadTarget({0.0, 0.0, 2.5}, 0.0);
  Pose T_G_tag1 = overheadTarget({1.15, 0.05, 2.45}, 0.3);
  Pose T_G_rect = overheadTarget({0.6, -0.4, 2.6}, -0.7);
  SiteTarget tag0 = squareTarget(0, 0.3, T_G_tag0);
  SiteTarget tag1 = squareTarget(1, 0.3, std::nullopt);  // truth T_G_tag1 is the simulator's only
  SiteTarget rect = rectangleTarget(2, 0.4, 0.25, T_G_rect);
  std::vector<SiteTarget> targets() const { return {tag0, tag1, rect}; }
};

TEST(HomographyCore, ChosenCandidateRecoversTrueCameraPoseGroundVehicle) {
  const Site site;
  HomographyCore core(options(true), site.targets());
  const Pose T_V_C = forwardCameraMount();
  ASSERT_EQ(setCamera(core, cameraInfo(T_V_C)), CameraDecision::kAccepted);
  const Eigen::Matrix3d K = intrinsicMatrix(cameraInfo(T_V_C));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  int checked = 0;
  double worst_position = 0, worst_rotation = 0;
  for (int trial = 0; trial < 400 && checked < 100; ++trial) {
    const Pose T_G_V =
        makePose(yawRotation(0.4 * u(rng)), Eigen::Vector3d(-1.0 + 0.8 * u(rng), 0.3 * u(rng), 0));
    const Pose T_G_C = T_G_V * T_V_C;
    std::vector<msg::TargetObservation> seen;
    if (inFront(site.tag0, site.T_G_tag0, T_G_C)) seen.push_back(observe(site.tag0, site.T_G_tag0, T_G_C, K));
    if (inFront(site.rect, site.T_G_rect, T_G_C)) seen.push_back(observe(site.rect, site.T_G_rect, T_G_C, K));
    if (seen.empty()) continue;
    const auto estimates = process(core, frame(1000 + trial, seen));
    ASSERT_EQ(estimates.size(), seen.size());
    for (const auto& e : estimates) {
      ASSERT_GE(e.chosen_index, 0) << e.choice_reason;
      EXPECT_EQ(e.choice_reason, "normal prior (planar constraint agrees)");
      EXPECT_EQ(e.reference_camera_id, kCameraId);
      EXPECT_EQ(e.reference_distance_m, kDRef);
      EXPECT_GT(e.margin, 0);
      EXPECT_EQ(e.candidates.size(), 4u);
      const Pose T_G_T = e.target_id == site.tag0.info.target_id ? site.T_G_tag0 : site.T_G_rect;
      const Pose T_G_C_est = T_G_T * cameraInTarget(e, static_cast<std::size_t>(e.chosen_index));
      worst_position = std::max(worst_position, (T_G_C_est.translation() - T_G_C.translation()).norm());
      worst_rotation = std::max(worst_rotation, rotationError(T_G_C_est, T_G_C));
      ++checked;
    }
  }
  EXPECT_GE(checked, 50);
  EXPECT_LT(worst_position, 1e-9);
  EXPECT_LT(worst_rotation, 1e-9);
}

TEST(HomographyCore, ChosenCandidateRecoversTrueCameraPoseAirVehicle) {
  const Site site;
  HomographyCore core(options(false), site.targets());
  ASSERT_EQ(setCamera(core, cameraInfo(Pose::Identity())), CameraDecision::kAccepted);
  const Eigen::Matrix3d K = intrinsicMatrix(cameraInfo(Pose::Identity()));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  int checked = 0;
  double worst_position = 0, worst_rotation = 0;
  for (int trial = 0; trial < 2000 && checked < 100; ++trial) {
    // A camera looking up at tag0 from 0.8..3 m below it, tilted up to ~35 deg, anywhere in yaw.
    const Eigen::Matrix3d R_G_C =
        expSO3(0.6 * Eigen::Vector3d(u(rng), u(rng), 0)) * yawRotation(M_PI * u(rng));
    const Eigen::Vector3d t(0.8 * u(rng), 0.8 * u(rng), 2.5 - (1.9 + 1.1 * u(rng)));
    const Pose T_G_C = makePose(R_G_C, t);
    if (!inFront(site.tag0, site.T_G_tag0, T_G_C)) continue;
    const auto estimates = process(core, frame(1000 + trial, {observe(site.tag0, site.T_G_tag0, T_G_C, K)}));
    ASSERT_EQ(estimates.size(), 1u);
    const auto& e = estimates.front();
    ASSERT_GE(e.chosen_index, 0) << e.choice_reason;
    EXPECT_EQ(e.choice_reason, "normal prior");
    const Pose T_G_C_est = site.T_G_tag0 * cameraInTarget(e, static_cast<std::size_t>(e.chosen_index));
    worst_position = std::max(worst_position, (T_G_C_est.translation() - T_G_C.translation()).norm());
    worst_rotation = std::max(worst_rotation, rotationError(T_G_C_est, T_G_C));
    // The chosen candidate reprojects the reference points onto the corners.
    EXPECT_LT(e.candidates[static_cast<std::size_t>(e.chosen_index)].reprojection_error_px, 1e-7);
    EXPECT_TRUE(e.candidates[static_cast<std::size_t>(e.chosen_index)].visible);
    ++checked;
  }
  EXPECT_EQ(checked, 100);
  EXPECT_LT(worst_position, 1e-9);
  EXPECT_LT(worst_rotation, 1e-9);
}

TEST(HomographyCore, HomographiesMapTheirPointsAndAlphaIsTheCentreDepthRatio) {
  const Site site;
  HomographyCore core(options(true), site.targets());
  const Pose T_V_C = forwardCameraMount();
  setCamera(core, cameraInfo(T_V_C));
  const Eigen::Matrix3d K = intrinsicMatrix(cameraInfo(T_V_C));
  const Pose T_G_C = makePose(yawRotation(0.1), Eigen::Vector3d(-0.9, 0.1, 0)) * T_V_C;
  ASSERT_TRUE(inFront(site.rect, site.T_G_rect, T_G_C));
  const auto observation = observe(site.rect, site.T_G_rect, T_G_C, K);
  const auto estimates = process(core, frame(10, {observation}));
  ASSERT_EQ(estimates.size(), 1u);
  const auto& e = estimates.front();
  const Eigen::Matrix3d G_plane = matrix(e.G_plane), G = matrix(e.G), H = matrix(e.H);
  const auto p_ref = localization::canonicalReferenceView(site.rect.corners_T, K, kDRef).p_ref_px;
  for (std::size_t i = 0; i < 4; ++i) {
    const Eigen::Vector2d p(observation.corners_px[2 * i], observation.corners_px[2 * i + 1]);
    EXPECT_LT((geometry::applyHomography(G_plane, site.rect.corners_T[i].head<2>()) - p).norm(), 1e-9);
    EXPECT_LT((geometry::applyHomography(G, p_ref[i]) - p).norm(), 1e-9);
  }
  // The reference view: corners at depth d*, the target's x along the camera's x.
  const Eigen::Vector3d p0 = K.inverse() * p_ref[0].homogeneous();
  EXPECT_NEAR(p0.x() * kDRef, site.rect.corners_T[0].x(), 1e-12);
  EXPECT_NEAR(p0.y() * kDRef, -site.rect.corners_T[0].y(), 1e-12);
  // H = K⁻¹ G K up to scale, middle singular value 1.
  const Eigen::Matrix3d H_from_G = K.inverse() * G * K;
  EXPECT_LT((H_from_G / H_from_G.norm() - H / H.norm()).norm(), 1e-9);
  EXPECT_NEAR(Eigen::JacobiSVD<Eigen::Matrix3d>(H).singularValues()(1), 1.0, 1e-12);
  // alpha = z*/z of the target's centre.
  const double z_centre = (T_G_C.inverse() * site.T_G_rect).translation().z();
  EXPECT_NEAR(e.alpha, kDRef / z_centre, 1e-9);
}

TEST(HomographyCore, UncalibratedTargetGetsPlaneHomographyOnly) {
  const Site site;
  HomographyCore core(options(true), site.targets());
  const Pose T_V_C = forwardCameraMount();
  setCamera(core, cameraInfo(T_V_C));
  const Eigen::Matrix3d K = intrinsicMatrix(cameraInfo(T_V_C));
  const Pose T_G_C = makePose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.6, 0, 0)) * T_V_C;
  ASSERT_TRUE(inFront(site.tag1, site.T_G_tag1, T_G_C));
  const auto observation = observe(site.tag1, site.T_G_tag1, T_G_C, K);
  const auto estimates = process(core, frame(10, {observation}));
  ASSERT_EQ(estimates.size(), 1u);
  const auto& e = estimates.front();
  EXPECT_EQ(e.chosen_index, -1);
  EXPECT_EQ(e.choice_reason, "target not calibrated");
  EXPECT_EQ(e.reference_camera_id, 0u);
  EXPECT_TRUE(e.candidates.empty());
  EXPECT_EQ(matrix(e.G), Eigen::Matrix3d::Zero());
  for (std::size_t i = 0; i < 4; ++i) {
    const Eigen::Vector2d p(observation.corners_px[2 * i], observation.corners_px[2 * i + 1]);
    EXPECT_LT((geometry::applyHomography(matrix(e.G_plane), site.tag1.corners_T[i].head<2>()) - p).norm(),
              1e-9);
  }
}

msg::TargetEstimate mapEstimate(const SiteTarget& target, const Pose& T_G_T, msg::TargetStatus status,
                                std::uint64_t source, std::uint64_t revision, std::int64_t stamp_ns) {
  msg::TargetEstimate m;
  m.target_id = target.info.target_id;
  m.source_id = source;
  m.target_name = target.info.name;
  m.family = target.info.family;
  m.code = target.info.code;
  m.size_m = 0.3;
  m.stamp_ns = stamp_ns;
  m.T_G_T = runtime::toMessage(T_G_T);
  m.status = status;
  m.revision = revision;
  return m;
}

TEST(HomographyCore, MapEstimatesCalibrateByStatusRevisionAndSource) {
  const Site site;
  HomographyCore core(options(true), site.targets());
  const auto id = site.tag1.info.target_id;
  EXPECT_FALSE(core.calibratedPose(id));
  const Pose chained = overheadTarget({1.0, 0, 2.5}, 0.0), calibrated = overheadTarget({1.1, 0, 2.5}, 0.0);
  EXPECT_EQ(setTarget(core, mapEstimate(site.tag1, chained, msg::TargetStatus::kChained, 7, 1, 100)),
            MapRecordDecision::kAccepted);
  EXPECT_FALSE(core.calibratedPose(id)) << "a chained target is not calibrated yet";
  EXPECT_EQ(setTarget(core, mapEstimate(site.tag1, calibrated, msg::TargetStatus::kCalibrated, 7, 2, 200)),
            MapRecordDecision::kAccepted);
  ASSERT_TRUE(core.calibratedPose(id));
  EXPECT_NEAR(core.calibratedPose(id)->translation().x(), 1.1, 1e-12);
  EXPECT_EQ(setTarget(core, mapEstimate(site.tag1, chained, msg::TargetStatus::kCalibrated, 7, 2, 200)),
            MapRecordDecision::kNotNewer);
  // Another source, newer: it wins; a surveyed one wins over a newer calibrated one.
  const Pose other = overheadTarget({1.2, 0, 2.5}, 0.0), surveyed = overheadTarget({1.15, 0, 2.5}, 0.0);
  setTarget(core, mapEstimate(site.tag1, other, msg::TargetStatus::kCalibrated, 8, 1, 300));
  EXPECT_NEAR(core.calibratedPose(id)->translation().x(), 1.2, 1e-12);
  setTarget(core, mapEstimate(site.tag1, surveyed, msg::TargetStatus::kSurveyed, 9, 1, 50));
  EXPECT_NEAR(core.calibratedPose(id)->translation().x(), 1.15, 1e-12);
  // The surveyed source retires it: the newest calibrated one (source 8) is used again.
  setTarget(core, mapEstimate(site.tag1, surveyed, msg::TargetStatus::kRetired, 9, 2, 60));
  EXPECT_NEAR(core.calibratedPose(id)->translation().x(), 1.2, 1e-12);
  // A restarted source (revisions from 1 again) with newer stamps is taken.
  EXPECT_EQ(setTarget(core, mapEstimate(site.tag1, calibrated, msg::TargetStatus::kCalibrated, 8, 1, 400)),
            MapRecordDecision::kAccepted);
  EXPECT_NEAR(core.calibratedPose(id)->translation().x(), 1.1, 1e-12);
  // The site's surveyed pose is overridden by a surveyed map estimate only.
  setTarget(core, mapEstimate(site.tag0, other, msg::TargetStatus::kCalibrated, 7, 5, 500));
  EXPECT_NEAR(core.calibratedPose(site.tag0.info.target_id)->translation().x(), 0.0, 1e-12);
  setTarget(core, mapEstimate(site.tag0, other, msg::TargetStatus::kSurveyed, 7, 6, 600));
  EXPECT_NEAR(core.calibratedPose(site.tag0.info.target_id)->translation().x(), 1.2, 1e-12);
  // Not in the site.
  SiteTarget stranger = squareTarget(99, 0.3, std::nullopt);
  EXPECT_EQ(setTarget(core, mapEstimate(stranger, other, msg::TargetStatus::kSurveyed, 7, 1, 1)),
            MapRecordDecision::kUnknownTarget);
  // (A record with a broken quaternion never reaches the core: the transport's validation drops it.)
}

TEST(HomographyCore, MapCalibratedTargetLocalizesTheCamera) {
  const Site site;
  HomographyCore core(options(true), site.targets());
  const Pose T_V_C = forwardCameraMount();
  setCamera(core, cameraInfo(T_V_C));
  const Eigen::Matrix3d K = intrinsicMatrix(cameraInfo(T_V_C));
  setTarget(core, mapEstimate(site.tag1, site.T_G_tag1, msg::TargetStatus::kCalibrated, 7, 1, 10));
  const Pose T_G_C = makePose(yawRotation(-0.2), Eigen::Vector3d(0.5, -0.1, 0)) * T_V_C;
  ASSERT_TRUE(inFront(site.tag1, site.T_G_tag1, T_G_C));
  const auto estimates = process(core, frame(10, {observe(site.tag1, site.T_G_tag1, T_G_C, K)}));
  ASSERT_EQ(estimates.size(), 1u);
  ASSERT_GE(estimates[0].chosen_index, 0);
  const Pose T_G_C_est =
      site.T_G_tag1 * cameraInTarget(estimates[0], static_cast<std::size_t>(estimates[0].chosen_index));
  EXPECT_LT((T_G_C_est.translation() - T_G_C.translation()).norm(), 1e-9);
}

TEST(HomographyCore, DropsAndCountsFramesItCannotUse) {
  const Site site;
  HomographyCore core(options(true), site.targets());
  const Pose T_V_C = forwardCameraMount();
  const Eigen::Matrix3d K = intrinsicMatrix(cameraInfo(T_V_C));
  const Pose T_G_C = makePose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.8, 0, 0)) * T_V_C;
  const auto tag0 = observe(site.tag0, site.T_G_tag0, T_G_C, K);

  auto r = processFrame(core, frame(100, {tag0}));
  EXPECT_TRUE(r.estimates.empty());
  EXPECT_EQ(r.counters, std::vector<std::string>{"dropped.unknown_camera"});
  setCamera(core, cameraInfo(T_V_C));

  auto other_vehicle = frame(100, {tag0});
  other_vehicle.vehicle_id = kVehicleId + 1;
  r = processFrame(core, other_vehicle);
  EXPECT_TRUE(r.estimates.empty());
  EXPECT_EQ(r.counters, std::vector<std::string>{"ignored.other_vehicle"});

  auto stranger = tag0;
  stranger.target_id = runtime::targetKey("apriltag36h11", 77);  // a tag the site does not have
  stranger.code = 77;
  r = processFrame(core, frame(100, {stranger, tag0, tag0}));
  ASSERT_EQ(r.estimates.size(), 1u);
  EXPECT_EQ(r.estimates[0].target_id, site.tag0.info.target_id);
  EXPECT_TRUE(contains(r.counters, "processed.frames"));
  EXPECT_TRUE(contains(r.counters, "dropped.unknown_target"));
  EXPECT_TRUE(contains(r.counters, "dropped.duplicate_target"));
  EXPECT_TRUE(contains(r.counters, "estimates.chosen"));

  r = processFrame(core, frame(100, {tag0}));
  EXPECT_EQ(r.counters, std::vector<std::string>{"dropped.duplicate_frame"});
  r = processFrame(core, frame(99, {tag0}));
  EXPECT_EQ(r.counters, std::vector<std::string>{"dropped.out_of_order_frame"});
  // Far back (a stale frame): dropped without a clock, and with a clock that says it is old.
  r = processFrame(core, frame(200'000'000'000, {tag0}));
  EXPECT_EQ(r.estimates.size(), 1u);
  // The wall clock is behind the old stream (a simulator that ran faster than real time).
  const std::int64_t now = 150'000'000'000;
  r = processFrame(core, frame(90'000'000'000, {tag0}), now);
  EXPECT_EQ(r.counters, std::vector<std::string>{"dropped.out_of_order_frame"});
  r = processFrame(core, frame(90'100'000'000, {tag0}));
  EXPECT_EQ(r.counters, std::vector<std::string>{"dropped.out_of_order_frame"});
  // Half a second back, near the clock: a stale frame, not a restart.
  r = processFrame(core, frame(199'500'000'000, {tag0}), 199'600'000'000);
  EXPECT_EQ(r.counters, std::vector<std::string>{"dropped.out_of_order_frame"});
  // A restarted camera stamping with the clock again: taken.
  r = processFrame(core, frame(now - 50'000'000, {tag0}));
  EXPECT_EQ(r.counters, std::vector<std::string>{"dropped.out_of_order_frame"}) << "no clock, no restart";
  r = processFrame(core, frame(now - 50'000'000, {tag0}), now);
  EXPECT_EQ(r.estimates.size(), 1u);
  EXPECT_TRUE(contains(r.counters, "restarted.camera_stream"));
  // A restarted stream on an old epoch: taken once only older frames came for 3 s of wall clock.
  r = processFrame(core, frame(1'000, {tag0}), now + 1'000'000'000);
  EXPECT_EQ(r.counters, std::vector<std::string>{"dropped.out_of_order_frame"});
  r = processFrame(core, frame(2'000, {tag0}), now + 3'500'000'000);
  EXPECT_EQ(r.counters, std::vector<std::string>{"dropped.out_of_order_frame"});
  r = processFrame(core, frame(3'000, {tag0}), now + 4'100'000'000);
  EXPECT_EQ(r.estimates.size(), 1u);
  EXPECT_TRUE(contains(r.counters, "restarted.camera_stream"));
  r = processFrame(core, frame(4'000, {tag0}), now + 4'200'000'000);
  EXPECT_EQ(r.estimates.size(), 1u);
  EXPECT_FALSE(contains(r.counters, "restarted.camera_stream"));

  // An empty frame is processed and yields nothing.
  r = processFrame(core, frame(5'000, {}));
  EXPECT_TRUE(r.estimates.empty());
  EXPECT_EQ(r.counters, std::vector<std::string>{"processed.frames"});
}

TEST(HomographyCore, DegenerateCornersGiveAStatusNotACrash) {
  const Site site;
  HomographyCore core(options(true), site.targets());
  setCamera(core, cameraInfo(forwardCameraMount()));
  auto make = [&](std::array<double, 8> corners) {
    msg::TargetObservation o;
    o.target_id = site.tag0.info.target_id;
    o.family = site.tag0.info.family;
    o.code = 0;
    o.corners_px = corners;
    return o;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  struct Case {
    std::array<double, 8> corners;
    const char* status;
  };
  const std::vector<Case> cases = {
      {{100, 100, 200, 100, 300, 100, 150, 200},
       geometry::toString(geometry::HomographyStatus::kCollinearPoints)},
      {{100, 100, 100, 100, 200, 200, 100, 200},
       geometry::toString(geometry::HomographyStatus::kDuplicatePoints)},
      {{nan, 100, 200, 100, 200, 200, 100, 200}, geometry::toString(geometry::HomographyStatus::kNonFinite)},
      {{inf, 100, 200, 100, 200, 200, 100, 200}, geometry::toString(geometry::HomographyStatus::kNonFinite)},
      {{0, 0, 0, 0, 0, 0, 0, 0}, geometry::toString(geometry::HomographyStatus::kDuplicatePoints)},
  };
  std::int64_t stamp = 1;
  for (const auto& c : cases) {
    const auto estimates = process(core, frame(stamp++, {make(c.corners)}));
    ASSERT_EQ(estimates.size(), 1u);
    EXPECT_EQ(estimates[0].chosen_index, -1);
    EXPECT_EQ(estimates[0].choice_reason, std::string("degenerate corners: ") + c.status);
    EXPECT_TRUE(estimates[0].candidates.empty());
    for (const double v : estimates[0].G_plane) EXPECT_TRUE(std::isfinite(v));
  }
  // Corners in the wrong order (a mirrored target: seen from behind) give no candidate in front.
  const Pose T_V_C = forwardCameraMount();
  const Eigen::Matrix3d K = intrinsicMatrix(cameraInfo(T_V_C));
  const Pose T_G_C = makePose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.8, 0, 0)) * T_V_C;
  auto mirrored = observe(site.tag0, site.T_G_tag0, T_G_C, K);
  std::swap(mirrored.corners_px[2], mirrored.corners_px[6]);
  std::swap(mirrored.corners_px[3], mirrored.corners_px[7]);
  const auto estimates = process(core, frame(stamp++, {mirrored}));
  ASSERT_EQ(estimates.size(), 1u);
  EXPECT_EQ(estimates[0].chosen_index, -1);
  EXPECT_EQ(
      estimates[0].choice_reason,
      std::string("decomposition: ") + geometry::toString(geometry::DecompositionStatus::kNoPositiveDepth));
}

TEST(HomographyCore, RejectsBadCameraInfo) {
  const Site site;
  HomographyCore core(options(true), site.targets());
  auto info = cameraInfo(forwardCameraMount());
  info.fx_px = 0;
  EXPECT_EQ(setCamera(core, info), CameraDecision::kInvalidIntrinsics);
  info = cameraInfo(forwardCameraMount());
  info.cy_px = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(setCamera(core, info), CameraDecision::kInvalidIntrinsics);
  info = cameraInfo(forwardCameraMount());
  info.T_V_C.quaternion_wxyz = {1, 1, 0, 0};
  EXPECT_EQ(setCamera(core, info), CameraDecision::kInvalidMounting);
  info = cameraInfo(forwardCameraMount());
  info.skew_px = 0.3;  // the feature service cannot undistort it: no service takes it
  EXPECT_EQ(setCamera(core, info), CameraDecision::kUnsupportedDistortion);
  info = cameraInfo(forwardCameraMount());
  info.vehicle_id = kVehicleId + 1;
  EXPECT_EQ(setCamera(core, info), CameraDecision::kOtherVehicle);
  // None of them made the camera known.
  EXPECT_EQ(processFrame(core, frame(5, {})).counters, std::vector<std::string>{"dropped.unknown_camera"});
}

TEST(HomographyCore, PureRotationAtTheReferenceCentre) {
  const Site site;
  HomographyCore core(options(false), site.targets());
  setCamera(core, cameraInfo(Pose::Identity()));
  const Eigen::Matrix3d K = intrinsicMatrix(cameraInfo(Pose::Identity()));
  const Pose T_G_C = site.T_G_tag0 * localization::canonicalReferenceCamera(kDRef) *
                     makePose(expSO3(Eigen::Vector3d(0.1, -0.05, 0.4)), Eigen::Vector3d::Zero());
  const auto estimates = process(core, frame(10, {observe(site.tag0, site.T_G_tag0, T_G_C, K)}));
  ASSERT_EQ(estimates.size(), 1u);
  ASSERT_EQ(estimates[0].chosen_index, 0) << estimates[0].choice_reason;
  EXPECT_EQ(estimates[0].candidates.size(), 1u);
  const Pose T_G_C_est = site.T_G_tag0 * cameraInTarget(estimates[0], 0);
  EXPECT_LT((T_G_C_est.translation() - T_G_C.translation()).norm(), 1e-9);
  EXPECT_LT(rotationError(T_G_C_est, T_G_C), 1e-9);
}

TEST(HomographyCore, PlanarConstraintDecidesWhenTheNormalPriorIsWrongUnderNoise) {
  // A camera 1 m below the target, d* = 2 m: the translation from the reference view runs along the
  // normal, where the two physical solutions have nearly the same normal and corner noise decides
  // between them. The planar constraint then decides.
  const Site site;
  // Straight up: camera x to the vehicle's right, y forward, z up.
  const Pose T_V_C = makePose(yawRotation(-M_PI / 2), Eigen::Vector3d(0.0, 0, 1.5));
  HomographyCore ground(options(true), site.targets()), air(options(false), site.targets());
  setCamera(ground, cameraInfo(T_V_C));
  setCamera(air, cameraInfo(T_V_C));
  const Eigen::Matrix3d K = intrinsicMatrix(cameraInfo(T_V_C));
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> noise(0, 0.5);
  int decided = 0, improved = 0, trials = 0;
  double ground_error = 0, air_error = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Pose T_G_C =
        makePose(yawRotation(M_PI * u(rng)), Eigen::Vector3d(0.15 * u(rng), 0.15 * u(rng), 0)) * T_V_C;
    auto o = observe(site.tag0, site.T_G_tag0, T_G_C, K);
    for (double& c : o.corners_px) c += noise(rng);
    const auto g = process(ground, frame(10 + trial, {o})), a = process(air, frame(10 + trial, {o}));
    ASSERT_EQ(g.size(), 1u);
    ASSERT_EQ(a.size(), 1u);
    if (g[0].chosen_index < 0 || a[0].chosen_index < 0) continue;
    ++trials;
    auto error = [&](const msg::HomographyEstimate& e) {
      const Pose T = site.T_G_tag0 * cameraInTarget(e, static_cast<std::size_t>(e.chosen_index));
      return (T.translation() - T_G_C.translation()).norm() + rotationError(T, T_G_C);
    };
    const double eg = error(g[0]), ea = error(a[0]);
    if (g[0].choice_reason.rfind("planar constraint decided", 0) == 0) {
      ++decided;
      if (eg < ea) ++improved;
      EXPECT_NE(g[0].chosen_index, a[0].chosen_index);
    } else {
      EXPECT_EQ(g[0].choice_reason, "normal prior (planar constraint agrees)");
      EXPECT_EQ(g[0].chosen_index, a[0].chosen_index);
    }
    ground_error += eg;
    air_error += ea;
  }
  std::printf(
      "planar constraint decided %d of %d (better in %d); mean error (m + rad) with it %.5f, normal prior "
      "only %.5f\n",
      decided, trials, improved, ground_error / trials, air_error / trials);
  EXPECT_GT(trials, 2900);
  EXPECT_GE(decided, 20) << "the normal prior was (almost) never overruled: the constraint is untested";
  EXPECT_GE(improved, decided * 3 / 4);
  EXPECT_LT(ground_error, air_error);
}

TEST(HomographyCore, SiteTargetsCarryOnlySurveyedPoses) {
  scenario::Scenario site;
  site.name = "s";
  scenario::Target surveyed, unknown, rect;
  surveyed.id = "a";
  surveyed.code = 4;
  surveyed.width_m = surveyed.height_m = 0.3;
  surveyed.surveyed = true;
  surveyed.T_G_T = overheadTarget({1, 2, 3}, 0);
  unknown = surveyed;
  unknown.id = "b";
  unknown.code = 5;
  unknown.surveyed = false;
  rect.id = "c";
  rect.family = scenario::TargetFamily::kRectangle;
  rect.colour = scenario::Colour::kBlue;
  rect.width_m = 0.4;
  rect.height_m = 0.2;
  site.targets = {surveyed, unknown, rect};
  scenario::Vehicle vehicle;
  vehicle.id = "wmr1";
  vehicle.kind = scenario::VehicleKind::kAir;
  site.vehicles = {vehicle};

  const auto targets = localization::siteTargets(site);
  ASSERT_EQ(targets.size(), 3u);
  EXPECT_EQ(targets[0].info.target_id, runtime::targetKey("apriltag36h11", 4));
  ASSERT_TRUE(targets[0].surveyed_T_G_T);
  EXPECT_NEAR(targets[0].surveyed_T_G_T->translation().y(), 2.0, 1e-15);
  EXPECT_FALSE(targets[1].surveyed_T_G_T);
  EXPECT_EQ(targets[2].info.target_id,
            runtime::targetKey("colour", static_cast<std::uint32_t>(scenario::Colour::kBlue)));
  EXPECT_NEAR(targets[2].corners_T[1].x(), 0.2, 1e-15);
  EXPECT_NEAR(targets[2].corners_T[1].y(), 0.1, 1e-15);

  scenario::Camera camera;
  camera.id = "wmr1-up";
  camera.intrinsics.width_px = 640;
  camera.intrinsics.height_px = 480;
  camera.intrinsics.fx = 500;
  camera.intrinsics.fy = 501;
  camera.intrinsics.cx = 320;
  camera.intrinsics.cy = 240;
  camera.T_V_C = overheadTarget({0.1, 0.2, 0.3}, 0.5);
  site.vehicles[0].cameras = {camera};
  const auto cameras = localization::siteCameras(site, "wmr1");
  ASSERT_EQ(cameras.size(), 1u);
  EXPECT_EQ(cameras[0].camera_id, runtime::stableId("wmr1-up"));
  EXPECT_EQ(cameras[0].vehicle_id, runtime::stableId("wmr1"));
  EXPECT_EQ(cameras[0].fy_px, 501);
  EXPECT_TRUE(localization::checkCamera(cameras[0]).camera->T_V_C.isApprox(camera.T_V_C, 1e-12));
  EXPECT_TRUE(localization::siteCameras(site, "nope").empty());

  const auto o = coreOptionsFor(site, "wmr1", 1.5);
  EXPECT_EQ(o.vehicle_id, runtime::stableId("wmr1"));
  EXPECT_FALSE(o.ground_vehicle);
  EXPECT_EQ(o.reference_distance_m, 1.5);
  try {
    coreOptionsFor(site, "nope", 2.0);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "no vehicle 'nope' in scenario 's'");
  }
  HomographyCoreOptions bad = o;
  bad.reference_distance_m = 0;
  EXPECT_THROW(HomographyCore(bad, targets), std::invalid_argument);
}

}  // namespace
}  // namespace daisy::services::homography
