#include "feature/feature_core.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <vector>

#include "runtime/ids.hpp"
#include "runtime/localization_messages.hpp"
#include "scenario/loader.hpp"
#include "scenario/truth.hpp"
#include "vision/renderer.hpp"

namespace daisy::feature {
namespace {

scenario::Scenario loadScenarioFile(const std::string& name) {
  auto loaded = scenario::loadScenario(std::string(DAISY_SCENARIO_DIR) + "/" + name);
  EXPECT_TRUE(loaded.ok()) << loaded.message();
  return *loaded.scenario;
}

msg::CameraInfo infoOf(const scenario::Camera& camera, const std::string& vehicle) {
  return runtime::toMessage(localization::calibrationOf(runtime::stableId(camera.id), runtime::stableId(vehicle),
                                                       camera.id, camera.intrinsics, camera.T_V_C),
                            1);
}

msg::Image imageOf(const cv::Mat& mat, std::uint64_t camera_id, std::int64_t stamp_ns, std::uint64_t sequence) {
  msg::Image image;
  image.camera_id = camera_id;
  image.vehicle_id = 99;
  image.stamp_ns = stamp_ns;
  image.sequence_number = sequence;
  image.width_px = static_cast<std::uint32_t>(mat.cols);
  image.height_px = static_cast<std::uint32_t>(mat.rows);
  image.encoding = mat.channels() == 1 ? "mono8" : "bgr8";
  image.step_bytes = static_cast<std::uint32_t>(mat.cols * mat.elemSize());
  image.pixels.resize(image.step_bytes * image.height_px);
  for (int r = 0; r < mat.rows; ++r) std::memcpy(image.pixels.data() + r * image.step_bytes, mat.ptr(r), image.step_bytes);
  return image;
}

/// A small valid camera and an image of it for the input checks.
struct Fixture {
  msg::CameraInfo info;
  msg::Image image;
  Fixture() {
    info.camera_id = 5;
    info.vehicle_id = 6;
    info.stamp_ns = 1;
    info.width_px = 64;
    info.height_px = 48;
    info.fx_px = info.fy_px = 60;
    info.cx_px = 32;
    info.cy_px = 24;
    info.distortion = {0, 0, 0, 0, 0};
    image = imageOf(cv::Mat(48, 64, CV_8UC1, cv::Scalar(128)), 5, 10, 1);
  }
};

TEST(FeatureInput, DropsImagesBeforeCameraInfo) {
  Fixture f;
  FeatureCore core(5, DetectorKind::kAprilTag);
  EXPECT_EQ(core.process(f.image).status, InputStatus::kNoCameraInfo);
  ASSERT_EQ(core.offerCameraInfo(runtime::toCalibration(f.info)), localization::CameraDecision::kAccepted);
  const FrameOutcome ok = core.process(f.image);
  EXPECT_EQ(ok.status, InputStatus::kOk) << ok.detail;
  EXPECT_TRUE(ok.features.targets.empty());  // a frame without targets still gives features
  EXPECT_EQ(ok.features.stamp_ns, 10);
  EXPECT_EQ(ok.features.camera_id, 5u);
}

TEST(FeatureInput, IgnoresOtherCamerasInfoAndRejectsUnusableInfo) {
  Fixture f;
  FeatureCore core(5, DetectorKind::kAprilTag);
  using localization::CameraDecision;
  auto offer = [&](const msg::CameraInfo& info) { return core.offerCameraInfo(runtime::toCalibration(info)); };
  msg::CameraInfo other = f.info;
  other.camera_id = 7;
  EXPECT_EQ(offer(other), CameraDecision::kOtherCamera);
  EXPECT_EQ(runtime::counterName(offer(other)), "ignored.camera_info_other_camera");
  EXPECT_FALSE(core.hasCameraInfo());
  msg::CameraInfo bad = f.info;
  bad.fx_px = 0;
  EXPECT_EQ(offer(bad), CameraDecision::kInvalidIntrinsics);
  EXPECT_EQ(runtime::counterName(offer(bad)), "dropped.camera_info_invalid_intrinsics");
  bad = f.info;
  bad.distortion = {0, 0, 0, 0, 0, 0.1};
  EXPECT_EQ(offer(bad), CameraDecision::kUnsupportedDistortion);
  bad = f.info;
  bad.skew_px = 0.5;
  EXPECT_EQ(offer(bad), CameraDecision::kUnsupportedDistortion);
  bad = f.info;
  bad.width_px = 0;
  EXPECT_EQ(offer(bad), CameraDecision::kInvalidIntrinsics);
  EXPECT_FALSE(core.hasCameraInfo());
  // Fewer than five coefficients are zero-padded.
  msg::CameraInfo short_distortion = f.info;
  short_distortion.distortion = {-0.1};
  const auto check = localization::checkCamera(runtime::toCalibration(short_distortion));
  ASSERT_TRUE(check.camera);
  EXPECT_EQ(check.camera->model.distortion[0], -0.1);
  EXPECT_EQ(check.camera->model.distortion[4], 0.0);
}

TEST(FeatureInput, CountsEachMalformedImageUnderItsReason) {
  Fixture f;
  FeatureCore core(5, DetectorKind::kAprilTag);
  ASSERT_EQ(core.offerCameraInfo(runtime::toCalibration(f.info)), localization::CameraDecision::kAccepted);
  auto statusOf = [&](const msg::Image& image) { return core.process(image).status; };
  msg::Image m = f.image;
  m.camera_id = 4;
  EXPECT_EQ(statusOf(m), InputStatus::kWrongCamera);
  m = f.image;
  m.encoding = "mono16";
  EXPECT_EQ(statusOf(m), InputStatus::kBadEncoding);
  m = f.image;
  m.step_bytes = 63;
  m.pixels.resize(63 * 48);
  EXPECT_EQ(statusOf(m), InputStatus::kBadStep);
  m = f.image;
  m.pixels.pop_back();
  EXPECT_EQ(statusOf(m), InputStatus::kByteCount);
  m = f.image;
  m.width_px = 32;
  m.step_bytes = 32;
  m.pixels.resize(32 * 48);
  std::string detail;
  EXPECT_EQ(core.checkImage(m, &detail), InputStatus::kSizeMismatch);
  EXPECT_EQ(detail, "32x48 image, CameraInfo says 64x48");
  // A padded row (step > width) is fine.
  m = f.image;
  m.step_bytes = 80;
  m.pixels.assign(80 * 48, 128);
  EXPECT_EQ(statusOf(m), InputStatus::kOk);
  // Below the detector's minimum size: the detector's own reason.
  msg::CameraInfo tiny = f.info;
  tiny.width_px = 8;
  tiny.height_px = 8;
  ASSERT_EQ(core.offerCameraInfo(runtime::toCalibration(tiny)), localization::CameraDecision::kAccepted);
  m = imageOf(cv::Mat(8, 8, CV_8UC1, cv::Scalar(0)), 5, 10, 1);
  EXPECT_EQ(statusOf(m), InputStatus::kDetectorRejected);
  EXPECT_STREQ(toString(InputStatus::kDetectorRejected), "detector_rejected");
  EXPECT_EQ(runtime::counterName(InputStatus::kSizeMismatch), "dropped.size_mismatch");
  EXPECT_STREQ(toString(InputStatus::kNoCameraInfo), "no_camera_info");
}

TEST(FeatureInput, RectanglesNeedColour) {
  Fixture f;
  FeatureCore core(5, DetectorKind::kRectangle);
  ASSERT_EQ(core.offerCameraInfo(runtime::toCalibration(f.info)), localization::CameraDecision::kAccepted);
  EXPECT_EQ(core.process(f.image).status, InputStatus::kBadEncoding);
  const msg::Image colour = imageOf(cv::Mat(48, 64, CV_8UC3, cv::Scalar(90, 90, 90)), 5, 10, 1);
  EXPECT_EQ(core.process(colour).status, InputStatus::kOk);
}

TEST(Detector, ChoiceFollowsTheScenario) {
  EXPECT_EQ(defaultDetector(nullptr), DetectorKind::kAprilTag);
  const auto aisle = loadScenarioFile("aisle-a.json");
  const auto rectangles = loadScenarioFile("greenhouse-rectangles.json");
  EXPECT_EQ(defaultDetector(&aisle), DetectorKind::kAprilTag);
  EXPECT_EQ(defaultDetector(&rectangles), DetectorKind::kRectangle);
  EXPECT_EQ(parseDetector("auto", DetectorKind::kRectangle), DetectorKind::kRectangle);
  EXPECT_EQ(parseDetector("apriltag", DetectorKind::kRectangle), DetectorKind::kAprilTag);
  EXPECT_FALSE(parseDetector("aruco", DetectorKind::kAprilTag));
}

/// Renders the scenario's camera at t_s, detects, and compares the features with the renderer's truth:
/// the undistorted truth corners are K * normalize(corner) of the exact projection.
void checkAgainstTruth(const std::string& file, std::size_t camera_index, DetectorKind kind, double t_s,
                       double max_corner_error_px, std::size_t min_targets) {
  const auto s = loadScenarioFile(file);
  const auto& vehicle = s.vehicles[0];
  const auto& camera = vehicle.cameras[camera_index];
  vision::RenderOptions options = vision::renderOptionsFrom(s.noise);
  options.format = kind == DetectorKind::kAprilTag ? vision::PixelFormat::kGrey8 : vision::PixelFormat::kBgr8;
  vision::Renderer renderer(s.targets, options);
  const vision::RenderedFrame frame = renderer.render(vehicle, camera, t_s);
  FeatureCore core(runtime::stableId(camera.id), kind);
  ASSERT_EQ(core.offerCameraInfo(runtime::toCalibration(infoOf(camera, vehicle.id))), localization::CameraDecision::kAccepted);
  const FrameOutcome outcome = core.process(imageOf(frame.image, runtime::stableId(camera.id), 123456789, 42));
  ASSERT_EQ(outcome.status, InputStatus::kOk) << outcome.detail;
  EXPECT_EQ(outcome.features.stamp_ns, 123456789);
  EXPECT_EQ(outcome.features.sequence_number, 42u);
  EXPECT_EQ(outcome.features.vehicle_id, 99u);
  EXPECT_GT(outcome.detect_us, 0.0);

  std::map<std::uint64_t, const vision::RenderedTarget*> expected;
  for (const auto& t : frame.targets) {
    const bool tag = t.family == scenario::TargetFamily::kAprilTag36h11;
    if ((kind == DetectorKind::kAprilTag) != tag || !t.fully_visible || t.min_side_px < 30) continue;
    const std::uint32_t code = tag ? static_cast<std::uint32_t>(t.code) : static_cast<std::uint32_t>(t.colour);
    expected[runtime::targetKey(tag ? runtime::kAprilTagFamily : runtime::kColourFamily, code)] = &t;
  }
  ASSERT_GE(expected.size(), min_targets) << "scene too empty for the test";
  std::size_t matched = 0;
  double worst = 0;
  for (const auto& obs : outcome.features.targets) {
    EXPECT_EQ(obs.family, kind == DetectorKind::kAprilTag ? "apriltag36h11" : "colour");
    EXPECT_EQ(obs.target_id, runtime::targetKey(obs.family, obs.code));
    const auto it = expected.find(obs.target_id);
    if (it == expected.end()) continue;  // partly visible or small: may be found, need not be
    ++matched;
    // A rectangle looks the same turned by half a turn: its corner order may start at corner 2.
    double best_order_error = std::numeric_limits<double>::infinity();
    for (int shift : kind == DetectorKind::kRectangle ? std::vector<int>{0, 2} : std::vector<int>{0}) {
      double order_error = 0;
      for (int i = 0; i < 4; ++i) {
        const Eigen::Vector2d truth = camera.intrinsics.K().topLeftCorner<2, 2>() *
                                          camera.intrinsics.normalize(it->second->corners_px[(i + shift) % 4]) +
                                      Eigen::Vector2d(camera.intrinsics.cx, camera.intrinsics.cy);
        const Eigen::Vector2d seen(obs.corners_px[2 * i], obs.corners_px[2 * i + 1]);
        order_error = std::max(order_error, (seen - truth).norm());
      }
      best_order_error = std::min(best_order_error, order_error);
    }
    worst = std::max(worst, best_order_error);
    for (int i = 0; i < 4; ++i) {
      const double xx = obs.corner_covariance_px2[4 * i], xy = obs.corner_covariance_px2[4 * i + 1];
      const double yx = obs.corner_covariance_px2[4 * i + 2], yy = obs.corner_covariance_px2[4 * i + 3];
      EXPECT_GT(xx, 0.0);
      EXPECT_GT(yy, 0.0);
      EXPECT_DOUBLE_EQ(xy, yx);
      EXPECT_GT(xx * yy - xy * yx, 0.0);
    }
  }
  EXPECT_EQ(matched, expected.size()) << "a fully visible target was missed";
  EXPECT_LT(worst, max_corner_error_px);
  std::printf("%s camera %s t=%.1f: %zu of %zu targets, worst corner error %.3f px, detect %.0f us\n", file.c_str(),
              camera.id.c_str(), t_s, matched, expected.size(), worst, outcome.detect_us);
}

TEST(FeatureContent, AprilTagCornersMatchRenderedTruth) {
  checkAgainstTruth("aisle-a.json", 0, DetectorKind::kAprilTag, 4.0, 0.3, 1);
}

TEST(FeatureContent, UndistortedCornersOfADistortedCameraMatchTruth) {
  checkAgainstTruth("aisle-a.json", 1, DetectorKind::kAprilTag, 12.0, 0.3, 1);
}

TEST(FeatureContent, RectangleCornersMatchRenderedTruth) {
  checkAgainstTruth("greenhouse-rectangles.json", 0, DetectorKind::kRectangle, 0.0, 0.6, 1);
}

}  // namespace
}  // namespace daisy::feature
