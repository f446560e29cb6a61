#include "detect.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <ostream>
#include <sstream>

#include "geometry/rotation.hpp"
#include "scenario/camera_info.hpp"
#include "scenario/loader.hpp"
#include "vision/apriltag_detector.hpp"
#include "vision/tag_pose.hpp"

namespace daisy::tools {
namespace {

namespace fs = std::filesystem;
using geometry::CameraModel;
using nlohmann::json;

bool isImageFile(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const char* known : {".png", ".jpg", ".jpeg", ".bmp", ".pgm", ".ppm", ".tif", ".tiff", ".webp"})
    if (ext == known) return true;
  return false;
}

/// The image files named by the inputs, in order; directories give their images sorted by name.
std::optional<std::vector<fs::path>> imagesOf(const std::vector<std::string>& inputs, std::ostream& err) {
  std::vector<fs::path> images;
  for (const std::string& input : inputs) {
    std::error_code ec;
    if (fs::is_directory(input, ec)) {
      std::vector<fs::path> in_dir;
      for (const auto& entry : fs::directory_iterator(input, ec))
        if (entry.is_regular_file() && isImageFile(entry.path())) in_dir.push_back(entry.path());
      if (ec) {
        err << "daisy detect: " << input << ": " << ec.message() << "\n";
        return std::nullopt;
      }
      if (in_dir.empty()) {
        err << "daisy detect: " << input << ": no image files in this directory\n";
        return std::nullopt;
      }
      std::sort(in_dir.begin(), in_dir.end());
      images.insert(images.end(), in_dir.begin(), in_dir.end());
    } else if (fs::exists(input, ec)) {
      images.emplace_back(input);
    } else {
      err << "daisy detect: " << input << ": no such file or directory\n";
      return std::nullopt;
    }
  }
  return images;
}

/// The camera the options give, nullopt when they give none; sets `problem` when they give a wrong one.
std::optional<CameraModel> cameraOf(const DetectOptions& o, std::string& problem) {
  if (!o.camera_info_path.empty()) {
    const auto loaded = scenario::loadCameraInfo(o.camera_info_path);
    if (!loaded.ok()) problem = loaded.message();
    return loaded.camera;
  }
  if (!o.scenario_path.empty()) {
    const auto loaded = scenario::loadScenario(o.scenario_path);
    if (!loaded.ok()) {
      problem = loaded.message();
      return std::nullopt;
    }
    std::string ids;
    for (const auto& vehicle : loaded.scenario->vehicles)
      for (const auto& camera : vehicle.cameras) {
        if (camera.id == o.camera_id) return camera.intrinsics;
        ids += (ids.empty() ? "" : ", ") + camera.id;
      }
    problem = o.scenario_path + ": no camera \"" + o.camera_id + "\" (it has " + (ids.empty() ? "none" : ids) + ")";
    return std::nullopt;
  }
  if (!o.fx) return std::nullopt;
  CameraModel camera;
  camera.fx = *o.fx;
  camera.fy = *o.fy;
  camera.cx = *o.cx;
  camera.cy = *o.cy;
  for (size_t i = 0; i < o.distortion.size() && i < camera.distortion.size(); ++i) camera.distortion[i] = o.distortion[i];
  return camera;  // its size is the image's
}

json poseJson(const geometry::PlanePoseResult& p) {
  const Eigen::Quaterniond q = geometry::unitQuaternion(p.T_C_T.linear());
  const Eigen::Vector3d t = p.T_C_T.translation();
  json covariance = json::array();
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) covariance.push_back(p.covariance(r, c));
  return {{"t_C_T_m", {t.x(), t.y(), t.z()}},
          {"q_C_T_wxyz", {q.w(), q.x(), q.y(), q.z()}},
          {"covariance", covariance},
          {"rms_px", p.rms_px}};
}

json tagJson(const vision::TargetDetection& d, const std::optional<geometry::PlanePoseSolutions>& pose) {
  json corners = json::array(), covariances = json::array();
  for (int k = 0; k < 4; ++k) {
    corners.push_back({d.corners_px[k].x(), d.corners_px[k].y()});
    const Eigen::Matrix2d& c = d.corner_covariances_px2[k];
    covariances.push_back({{c(0, 0), c(0, 1)}, {c(1, 0), c(1, 1)}});
  }
  json tag = {{"id", d.id},
              {"hamming", d.hamming},
              {"decision_margin", d.quality},
              {"refined", d.refined},
              {"corners_px", corners},
              {"corner_covariances_px2", covariances}};
  if (pose && pose->ok()) {
    json p = poseJson(pose->best);
    p["ambiguous"] = pose->ambiguous;
    if (pose->runner_up) {
      p["runner_up"] = poseJson(*pose->runner_up);
      p["error_ratio"] = pose->error_ratio;
      p["chi2_gap"] = pose->chi2_gap;
    }
    tag["pose"] = p;
  }
  return tag;
}

/// "t (x, y, z) m, roll pitch yaw (deg) σ ..." of one solution.
std::string poseText(const geometry::PlanePoseResult& p) {
  const Eigen::Vector3d t = p.T_C_T.translation();
  const Eigen::Vector3d n = p.T_C_T.linear().col(2);
  const double tilt = std::acos(std::clamp(std::abs(n.dot(t.normalized())), 0.0, 1.0)) * 180.0 / M_PI;
  std::ostringstream s;
  s << std::fixed << std::setprecision(4) << "t_C_T (" << t.x() << ", " << t.y() << ", " << t.z() << ") m ±"
    << std::setprecision(4) << std::sqrt(p.covariance.topLeftCorner<3, 3>().trace()) << std::setprecision(1)
    << ", tilt from the line of sight " << tilt << " deg ±"
    << std::sqrt(p.covariance.bottomRightCorner<3, 3>().trace()) * 180.0 / M_PI << ", rms " << std::setprecision(3)
    << p.rms_px << " px";
  return s.str();
}

void drawTag(cv::Mat& canvas, const vision::TargetDetection& d, const CameraModel& camera,
             const std::optional<geometry::PlanePoseSolutions>& pose, double tag_size_m) {
  const cv::Scalar outline = pose && pose->ambiguous ? cv::Scalar(0, 200, 255) : cv::Scalar(0, 255, 0);
  for (int k = 0; k < 4; ++k) {
    const auto& a = d.corners_px[k];
    const auto& b = d.corners_px[(k + 1) % 4];
    cv::line(canvas, {cvRound(a.x()), cvRound(a.y())}, {cvRound(b.x()), cvRound(b.y())}, outline, 1, cv::LINE_AA);
  }
  const Eigen::Vector2d c0 = d.corners_px[0];
  cv::circle(canvas, {cvRound(c0.x()), cvRound(c0.y())}, 3, cv::Scalar(255, 0, 255), -1, cv::LINE_AA);
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& p : d.corners_px) centre += p / 4;
  cv::putText(canvas, std::to_string(d.id) + (pose && pose->ambiguous ? "?" : ""),
              {cvRound(centre.x()) - 8, cvRound(centre.y()) + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 255), 1,
              cv::LINE_AA);
  if (!pose || !pose->ok()) return;
  // Axes of the best solution: x red, y green, z (out of the printed face) blue, half a tag long.
  const geometry::Pose& T = pose->best.T_C_T;
  const auto origin = camera.project(T.translation());
  const cv::Scalar colours[3] = {{0, 0, 255}, {0, 255, 0}, {255, 0, 0}};
  for (int axis = 0; axis < 3; ++axis) {
    const auto tip = camera.project(T * (Eigen::Vector3d::Unit(axis) * tag_size_m / 2));
    if (!origin || !tip) continue;
    cv::line(canvas, {cvRound(origin->x()), cvRound(origin->y())}, {cvRound(tip->x()), cvRound(tip->y())},
             colours[axis], 2, cv::LINE_AA);
  }
}

}  // namespace

int runDetect(const DetectOptions& options, std::ostream& out, std::ostream& err) {
  std::string problem;
  const std::optional<CameraModel> camera = cameraOf(options, problem);
  if (!problem.empty()) {
    err << "daisy detect: " << problem << "\n";
    return 2;
  }
  if (options.tag_size_m && !camera) {
    err << "daisy detect: a pose needs the camera's intrinsics: give --camera-info FILE, --scenario FILE --camera ID, "
           "or --fx --fy --cx --cy\n";
    return 2;
  }
  const auto images = imagesOf(options.inputs, err);
  if (!images) return 2;
  if (!options.draw_dir.empty()) {
    std::error_code ec;
    fs::create_directories(options.draw_dir, ec);
    if (ec) {
      err << "daisy detect: --draw " << options.draw_dir << ": " << ec.message() << "\n";
      return 2;
    }
  }

  vision::AprilTagDetector detector;
  json report = {{"images", json::array()}};
  int failures = 0;
  for (const fs::path& path : *images) {
    json entry = {{"file", path.string()}};
    const auto fail = [&](const std::string& why) {
      err << "daisy detect: " << path.string() << ": " << why << "\n";
      entry["error"] = why;
      report["images"].push_back(entry);
      ++failures;
    };
    const cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR);
    if (image.empty()) {
      fail("not an image OpenCV can read");
      continue;
    }
    CameraModel used = camera ? *camera : vision::nominalCamera(image.cols, image.rows);
    if (used.width_px == 0) {  // --fx ...: the camera is the image's size
      used.width_px = image.cols;
      used.height_px = image.rows;
    }
    if (used.width_px != image.cols || used.height_px != image.rows) {
      fail("the image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) + ", the camera " +
           std::to_string(used.width_px) + "x" + std::to_string(used.height_px));
      continue;
    }
    const vision::DetectionResult result = detector.detect(image, used);
    if (!result.ok()) {
      fail(result.reason);
      continue;
    }
    entry["width_px"] = image.cols;
    entry["height_px"] = image.rows;
    entry["tags"] = json::array();
    std::ostringstream text;
    text << path.string() << ": " << result.detections.size() << (result.detections.size() == 1 ? " tag" : " tags")
         << " (" << image.cols << "x" << image.rows << ")\n";
    cv::Mat canvas = options.draw_dir.empty() ? cv::Mat() : image.clone();
    for (const vision::TargetDetection& d : result.detections) {
      std::optional<geometry::PlanePoseSolutions> pose;
      if (options.tag_size_m) pose = vision::tagPose(d, used, *options.tag_size_m);
      entry["tags"].push_back(tagJson(d, pose));
      text << std::fixed << std::setprecision(2) << "  tag " << d.id << ": corners";
      for (const auto& c : d.corners_px) text << " (" << c.x() << ", " << c.y() << ")";
      text << " px, σ " << std::setprecision(3) << vision::meanCornerSigmaPx(d) << " px"
           << (d.refined ? "" : " (not refined)") << ", margin " << std::setprecision(0) << d.quality << "\n";
      if (pose && !pose->ok()) text << "    pose: none (" << geometry::toString(pose->best.status) << ")\n";
      if (pose && pose->ok()) {
        text << "    pose" << (pose->ambiguous ? " (AMBIGUOUS)" : "") << ": " << poseText(pose->best) << "\n";
        if (pose->runner_up)
          text << "    runner-up: " << poseText(*pose->runner_up) << "; fits " << std::setprecision(2)
               << pose->error_ratio << "x worse, chi2 gap " << std::setprecision(1) << pose->chi2_gap << "\n";
      }
      if (!canvas.empty()) drawTag(canvas, d, used, pose, options.tag_size_m.value_or(0));
    }
    if (!canvas.empty()) {
      const fs::path drawn = fs::path(options.draw_dir) / (path.stem().string() + ".png");
      if (!cv::imwrite(drawn.string(), canvas)) {
        fail("could not write " + drawn.string());
        continue;
      }
      entry["drawn"] = drawn.string();
    }
    report["images"].push_back(entry);
    if (!options.json) out << text.str();
  }
  if (options.json) out << report.dump(2) << "\n";
  return failures > 0 ? 1 : 0;
}

}  // namespace daisy::tools
