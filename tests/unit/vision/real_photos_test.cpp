// The AprilTag detector on real photographs (tests/data/real-photos, every image below it): with its
// default parameters it finds every tag libapriltag finds at full resolution in the same image (computed
// here, not stored), with no other ids, and its corners agree with libapriltag's. Tags with a corner
// within 3 px of the image's border are left out (daisy drops a tag its edges show to be cut). The same
// on rendered frames, where the truth is known.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "scenario/camera_info.hpp"
#include "vision/apriltag_detector.hpp"
#include "vision/detector_evaluation.hpp"
#include "vision/renderer.hpp"
#include "vision/tag_pose.hpp"
#include "libapriltag_reference.hpp"


namespace {

using daisy::geometry::CameraModel;
using namespace daisy::vision;
using daisy::vision::testing::atImageBorder;
using daisy::vision::testing::LibAprilTagReference;
using daisy::vision::testing::photographsUnder;

TEST(RealPhotos, DefaultsFindEveryTagLibAprilTagFindsAtFullResolution) {
  const std::vector<std::filesystem::path> images = photographsUnder(DAISY_REAL_PHOTOS_DIR);
  ASSERT_GE(images.size(), 26u) << "the photographs under " << DAISY_REAL_PHOTOS_DIR;
  LibAprilTagReference reference_detector;
  AprilTagDetector detector;
  int expected = 0, found = 0, wrong = 0, at_image_border = 0;
  double worst_corner_px = 0, smallest_side_px = 1e9;
  std::map<std::string, std::pair<int, int>> per_set;  // folder: found, expected
  for (const auto& path : images) {
    const cv::Mat grey = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(grey.empty()) << path;
    const std::vector<TargetDetection> references = reference_detector.detect(grey).detections;
    const DetectionResult result = detector.detect(grey, nominalCamera(grey.cols, grey.rows));
    ASSERT_TRUE(result.ok()) << path << ": " << result.reason;
    std::vector<bool> used(result.detections.size(), false);
    auto& set = per_set[path.parent_path().filename().string()];
    for (const TargetDetection& r : references) {
      // A tag at the image's border may be cut by it, its corners then wrong: daisy need not report it
      // (AprilTagDetectorParams::drop_unrefined), nor may it report it elsewhere.
      const double side_px = shortestSidePx(r.corners_px);
      if (atImageBorder(r.corners_px, grey)) {
        ++at_image_border;
        for (size_t i = 0; i < result.detections.size(); ++i)
          if (!used[i] && result.detections[i].id == r.id &&
              (result.detections[i].corners_px[0] - r.corners_px[0]).norm() < 10)
            used[i] = true;
        continue;
      }
      ++expected;
      ++set.second;
      smallest_side_px = std::min(smallest_side_px, side_px);
      bool matched = false;
      for (size_t i = 0; i < result.detections.size() && !matched; ++i) {
        if (used[i] || result.detections[i].id != r.id) continue;
        double worst = 0;
        for (int k = 0; k < 4; ++k) worst = std::max(worst, (result.detections[i].corners_px[k] - r.corners_px[k]).norm());
        if (worst > 3.0) continue;  // the same id elsewhere in the image
        used[i] = matched = true;
        worst_corner_px = std::max(worst_corner_px, worst);
        // Two sub-pixel refinements of one edge differ by a fraction of a pixel; more is a wrong corner.
        EXPECT_LT(worst, 1.5) << path.filename() << " tag " << r.id;
      }
      EXPECT_TRUE(matched) << path.filename() << ": tag " << r.id << " (" << side_px << " px a side) not found";
      found += matched;
      set.first += matched;
    }
    for (size_t i = 0; i < used.size(); ++i) {
      if (used[i]) continue;
      ++wrong;
      ADD_FAILURE() << path.filename() << ": tag " << result.detections[i].id << " that libapriltag does not see";
    }
  }
  for (const auto& [folder, counts] : per_set)
    std::printf("%s: %d of %d tags\n", folder.c_str(), counts.first, counts.second);
  std::printf("real photos: %zu images, %d of %d tags found, %d other ids, smallest tag %.1f px, corners within %.2f px "
              "of libapriltag's; %d more tags at the image border left out\n",
              images.size(), found, expected, wrong, smallest_side_px, worst_corner_px, at_image_border);
  EXPECT_GE(expected, 71);
}

TEST(RealPhotos, DefaultsMatchLibAprilTagOnRenderedFrames) {
  CameraModel camera;
  camera.width_px = 640;
  camera.height_px = 480;
  camera.fx = camera.fy = 600;
  camera.cx = 319.5;
  camera.cy = 239.5;
  TargetLayoutParams layout;
  layout.count = 4;
  layout.min_side_px = 16;  // below what the decimated detector found
  layout.max_side_px = 120;
  RenderOptions options;
  options.intensity_sigma = 3.0;
  const std::vector<RenderedFrame> frames = renderRandomFrames(camera, layout, options, 40, 77);
  LibAprilTagReference reference_detector;
  AprilTagDetector detector;
  DetectionScore ours, theirs;
  for (const RenderedFrame& frame : frames) {
    scoreFrame(frame, detector.detect(frame.image, camera), ours);
    scoreFrame(frame, reference_detector.detect(frame.image), theirs);
  }
  std::printf("rendered: daisy found %d of %d (%d false), corner RMSE %.3f px; libapriltag %d (%d false), %.3f px\n",
              ours.matched, ours.expected, ours.false_detections, ours.cornerRmsePx(), theirs.matched,
              theirs.false_detections, theirs.cornerRmsePx());
  EXPECT_GE(ours.matched, theirs.matched);
  EXPECT_EQ(ours.false_detections, 0);
  EXPECT_LE(ours.cornerRmsePx(), theirs.cornerRmsePx());
}

/// The tag's normal in the camera frame, taken toward the camera.
Eigen::Vector3d normalTowardCamera(const daisy::geometry::Pose& T_C_T) {
  const Eigen::Vector3d n = T_C_T.linear().col(2);
  return n.dot(T_C_T.translation()) > 0 ? Eigen::Vector3d(-n) : n;
}

// test_info.yaml: one 65 mm tag in front of the camera, turned by the angle in the file name about its
// vertical axis (set by hand: about 2 degrees). The camera looks down at it (the normals lean 5-15
// degrees out of the camera's x-z plane), so the yaw is measured about the turning axis itself: the axis
// the confident normals sweep around (the normal of the plane they lie in, fitted without the nominal
// angles), from the direction facing the camera.
TEST(RealPhotos, RotationPhotosGiveTheYawOrSayTheyAreAmbiguous) {
  const std::string dir = std::string(DAISY_REAL_PHOTOS_DIR) + "/dt-apriltags/";
  const auto info = daisy::scenario::loadCameraInfo(dir + "camera_info/rotation.yaml");
  ASSERT_TRUE(info.ok()) << info.message();
  AprilTagDetector detector;
  struct View {
    int nominal_deg;
    daisy::geometry::PlanePoseSolutions pose;
    double sigma_px;
  };
  std::vector<View> views;
  for (int nominal = -70; nominal <= 70; nominal += 10) {
    const std::string file = "test_image_rotation_" + std::to_string(nominal) + ".png";
    const cv::Mat grey = cv::imread(dir + file, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(grey.empty()) << file;
    const DetectionResult result = detector.detect(grey, *info.camera);
    ASSERT_EQ(result.detections.size(), 1u) << file;
    views.push_back({nominal, tagPose(result.detections[0], *info.camera, 0.065), meanCornerSigmaPx(result.detections[0])});
    ASSERT_TRUE(views.back().pose.ok()) << file;
  }
  // The turning axis: the normals n_i lie on a cone about it, n_i . a = const.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int confident = 0;
  for (const View& v : views)
    if (!v.pose.ambiguous) mean += normalTowardCamera(v.pose.best.T_C_T), ++confident;
  ASSERT_GE(confident, 3);
  mean /= confident;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const View& v : views)
    if (!v.pose.ambiguous) {
      const Eigen::Vector3d d = normalTowardCamera(v.pose.best.T_C_T) - mean;
      scatter += d * d.transpose();
    }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
  Eigen::Vector3d axis = eigen.eigenvectors().col(0);
  if (axis.y() > 0) axis = -axis;  // up is -y in the camera
  const Eigen::Vector3d facing = (Eigen::Vector3d(0, 0, -1) - axis * -axis.z()).normalized();
  const auto yawDeg = [&](const daisy::geometry::Pose& T_C_T) {
    const Eigen::Vector3d n = normalTowardCamera(T_C_T);
    return std::atan2(axis.dot(facing.cross(n)), facing.dot(n)) * 180.0 / M_PI;
  };
  std::printf("turning axis in the camera (%.3f, %.3f, %.3f)\n", axis.x(), axis.y(), axis.z());
  int ambiguous = 0, within_3deg = 0;
  double worst_deg = 0, worst_sigmas = 0;
  for (const View& v : views) {
    const double yaw = yawDeg(v.pose.best.T_C_T);
    // Its sigma about the axis, from the pose's covariance (rotation over (δθ) in C).
    const double sigma_deg =
        std::sqrt(axis.dot(v.pose.best.covariance.bottomRightCorner<3, 3>() * axis)) * 180.0 / M_PI;
    const double other = v.pose.runner_up ? yawDeg(v.pose.runner_up->T_C_T) : NAN;
    std::printf("%4d deg: yaw %6.1f ± %.1f (runner-up %6.1f), rms %.3f / %.3f px, ratio %.1f, chi2 gap %.0f, corner "
                "sigma %.3f px, fit scale %.0f%s\n",
                v.nominal_deg, yaw, sigma_deg, other, v.pose.best.rms_px, v.pose.runner_up ? v.pose.runner_up->rms_px : NAN,
                v.pose.error_ratio, v.pose.chi2_gap, v.sigma_px, v.pose.fit_scale, v.pose.ambiguous ? "  AMBIGUOUS" : "");
    if (v.pose.ambiguous) {
      ++ambiguous;
      EXPECT_TRUE(v.pose.runner_up.has_value()) << v.nominal_deg << " deg: ambiguous without a second solution";
      continue;
    }
    // A confident pose is within 3 degrees of the nominal, or says it is not that sure: beyond 3 degrees,
    // by less than 3 of its sigmas. Where the tag is seen obliquely it must be sure (under 1 degree).
    const double error = std::abs(yaw - v.nominal_deg);
    worst_deg = std::max(worst_deg, error);
    worst_sigmas = std::max(worst_sigmas, std::max(0.0, error - 3.0) / sigma_deg);
    within_3deg += error <= 3.0;
    EXPECT_LE(error, 3.0 + 3.0 * sigma_deg) << v.nominal_deg << " deg: a confident wrong pose (yaw " << yaw << " ± "
                                            << sigma_deg << ")";
    if (std::abs(v.nominal_deg) >= 40) {
      EXPECT_LT(sigma_deg, 1.0) << v.nominal_deg << " deg";
    }
  }
  std::printf("rotation photos: %d confident, %d of them within 3 deg (worst %.1f deg, %.1f sigma beyond 3 deg), %d "
              "ambiguous\n",
              confident, within_3deg, worst_deg, worst_sigmas, ambiguous);
}

}  // namespace
