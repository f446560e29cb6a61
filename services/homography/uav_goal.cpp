#include "homography/uav_goal.hpp"

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "runtime/atomic_file.hpp"
#include "runtime/detection_message.hpp"
#include "localization/site.hpp"
#include "runtime/ids.hpp"
#include "vision/apriltag_detector.hpp"
#include "vision/renderer.hpp"

namespace daisy::services::homography {
namespace {

using nlohmann::json;
constexpr const char* kFormat = "daisy-uav-goal/1";

// The file keeps a target's corners and covariances flat, as daisy/features does: x0 y0 x1 ... and the
// four 2x2 matrices row by row.
std::array<double, 8> flatCorners(const localization::TargetView& view) {
  std::array<double, 8> out{};
  for (std::size_t k = 0; k < 4; ++k) {
    out[2 * k] = view.corners_px[k].x();
    out[2 * k + 1] = view.corners_px[k].y();
  }
  return out;
}

std::array<double, 16> flatCovariances(const localization::TargetView& view) {
  std::array<double, 16> out{};
  for (std::size_t k = 0; k < 4; ++k)
    for (int e = 0; e < 4; ++e) out[4 * k + static_cast<std::size_t>(e)] = view.covariances_px2[k](e / 2, e % 2);
  return out;
}

localization::TargetView viewFromFlat(const std::array<double, 8>& corners, const std::array<double, 16>& covariances) {
  localization::TargetView view;
  for (std::size_t k = 0; k < 4; ++k) {
    view.corners_px[k] = Eigen::Vector2d(corners[2 * k], corners[2 * k + 1]);
    for (int e = 0; e < 4; ++e) view.covariances_px2[k](e / 2, e % 2) = covariances[4 * k + static_cast<std::size_t>(e)];
  }
  return view;
}

}  // namespace

const localization::TargetView* UavGoal::find(std::uint64_t target_id) const {
  for (const auto& t : targets)
    if (t.target_id == target_id) return &t;
  return nullptr;
}

UavGoalResult goalFromImages(const std::vector<cv::Mat>& images, const geometry::CameraModel& camera,
                             const std::string& source) {
  UavGoalResult out;
  vision::AprilTagDetector detector;
  std::map<std::uint64_t, std::vector<localization::TargetView>> seen;
  for (std::size_t i = 0; i < images.size(); ++i) {
    const vision::DetectionResult detected = detector.detect(images[i], camera);
    if (!detected.ok()) {
      out.error = source + ": image " + std::to_string(i + 1) + ": " + detected.reason;
      return out;
    }
    for (const auto& d : detected.detections)
      if (auto view = runtime::targetViewOf(d)) seen[view->target_id].push_back(std::move(*view));
  }
  UavGoal goal;
  goal.camera = camera;
  goal.camera.distortion = {};  // the corners are undistorted
  goal.source = source + (images.size() > 1 ? " (" + std::to_string(images.size()) + " images)" : "");
  for (auto& [id, views] : seen) {
    localization::TargetView mean = views.front();
    const double n = static_cast<double>(views.size());
    for (std::size_t k = 0; k < 4; ++k) {
      Eigen::Vector2d corner = Eigen::Vector2d::Zero();
      Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
      for (const auto& v : views) {
        corner += v.corners_px[k];
        covariance += v.covariances_px2[k];
      }
      mean.corners_px[k] = corner / n;
      // Not shrunk by n: the images show one still scene, so the detector's error at that pose is the same
      // in each (measured on generated motherships: averaged corners 0.02-0.07 px off, where σ/√30 claimed
      // 0.005 px and left e_v's NEES at 21-26 for 3), and only the noise's part would average out.
      mean.covariances_px2[k] = covariance / n;
    }
    goal.targets.push_back(std::move(mean));
  }
  if (goal.targets.empty()) {
    out.error = source + ": no AprilTag found";
    return out;
  }
  out.goal = std::move(goal);
  return out;
}

UavGoalResult goalFromScenario(const scenario::Scenario& scenario, const std::string& camera_name, int images) {
  UavGoalResult out;
  if (!scenario.reference_camera_pose) {
    out.error = "scenario " + scenario.name + ": no reference_camera_pose (where the a-priori image is taken)";
    return out;
  }
  const scenario::Camera* camera = nullptr;
  for (const auto& v : scenario.vehicles)
    for (const auto& c : v.cameras)
      if (c.id == camera_name) camera = &c;
  if (camera == nullptr) {
    out.error = "scenario " + scenario.name + ": no camera \"" + camera_name + "\"";
    return out;
  }
  std::vector<scenario::Target> targets = scenario.targets;
  for (auto& target : targets) {
    if (!target.mounted()) continue;
    for (const auto& v : scenario.vehicles)
      if (v.id == target.mounted_on) {
        if (!v.desired_pose) {
          out.error = "scenario " + scenario.name + ": vehicle " + v.id + " carries target " + target.id +
                      " but has no desired_pose";
          return out;
        }
        target.T_G_T = *v.desired_pose * target.T_V_T;
      }
  }
  vision::Renderer renderer(targets, vision::renderOptionsFrom(scenario.noise));
  std::vector<cv::Mat> frames;
  for (int i = 0; i < std::max(images, 1); ++i)
    frames.push_back(renderer.render(camera->intrinsics, *scenario.reference_camera_pose,
                                     runtime::stableId("a-priori image " + std::to_string(i)))
                         .image);
  UavGoalResult goal = goalFromImages(frames, camera->intrinsics,
                                      "rendered from scenario " + scenario.name + " at reference_camera_pose");
  // The scenario knows where I_R looked: R*_r of its surveyed reference object is known (Remark 1).
  const scenario::Target* reference = nullptr;
  for (const auto& t : scenario.targets)
    if (t.surveyed && !t.mounted() && goal.goal &&
        goal.goal->find(localization::targetId(t)))
      reference = &t;
  if (goal.goal && reference)
    goal.goal->reference_rotation =
        Eigen::Quaterniond(scenario.reference_camera_pose->linear().transpose() * reference->T_G_T.linear()).normalized();
  return goal;
}

std::string goalToJson(const UavGoal& goal) {
  json targets = json::array();
  for (const auto& t : goal.targets)
    targets.push_back({{"family", t.family}, {"code", t.code}, {"corners_px", flatCorners(t)},
                       {"corner_covariance_px2", flatCovariances(t)}});
  const auto& c = goal.camera;
  json extra = json::object();
  if (goal.reference_rotation) {
    const auto& q = *goal.reference_rotation;
    extra["reference_rotation_wxyz"] = {q.w(), q.x(), q.y(), q.z()};
  }
  return json{{"format", kFormat},
              {"source", goal.source},
              {"known", extra},
              {"camera", {{"width", c.width_px}, {"height", c.height_px}, {"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx},
                          {"cy", c.cy}}},
              {"targets", targets}}
             .dump(1);
}

UavGoalResult goalFromJson(const std::string& text, const std::string& source_name) {
  UavGoalResult out;
  try {
    const json j = json::parse(text);
    if (j.value("format", "") != kFormat) {
      out.error = source_name + ": format must be \"" + kFormat + "\"";
      return out;
    }
    UavGoal goal;
    goal.source = j.value("source", source_name);
    const json& c = j.at("camera");
    goal.camera.width_px = c.at("width").get<int>();
    goal.camera.height_px = c.at("height").get<int>();
    goal.camera.fx = c.at("fx").get<double>();
    goal.camera.fy = c.at("fy").get<double>();
    goal.camera.cx = c.at("cx").get<double>();
    goal.camera.cy = c.at("cy").get<double>();
    if (!goal.camera.isValid()) {
      out.error = source_name + ": camera: invalid intrinsics";
      return out;
    }
    if (j.contains("known") && j.at("known").contains("reference_rotation_wxyz")) {
      const auto q = j.at("known").at("reference_rotation_wxyz").get<std::array<double, 4>>();
      const Eigen::Quaterniond rotation(q[0], q[1], q[2], q[3]);
      if (!(std::abs(rotation.norm() - 1) < 1e-6)) {
        out.error = source_name + ": known.reference_rotation_wxyz must be a unit quaternion";
        return out;
      }
      goal.reference_rotation = rotation;
    }
    for (const json& t : j.at("targets")) {
      localization::TargetView view = viewFromFlat(t.at("corners_px").get<std::array<double, 8>>(),
                                                   t.at("corner_covariance_px2").get<std::array<double, 16>>());
      view.family = t.at("family").get<std::string>();
      view.code = t.at("code").get<std::uint32_t>();
      view.target_id = runtime::targetKey(view.family, view.code);
      if (!localization::isFinite(view)) {
        out.error = source_name + ": target " + std::to_string(view.code) +
                    ": corners_px and corner_covariance_px2 must be finite";
        return out;
      }
      goal.targets.push_back(std::move(view));
    }
    out.goal = std::move(goal);
  } catch (const json::exception& e) {
    out.error = source_name + ": " + e.what();
  }
  return out;
}

UavGoalResult loadGoalFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {std::nullopt, path + ": cannot open file"};
  std::stringstream buffer;
  buffer << in.rdbuf();
  return goalFromJson(buffer.str(), path);
}

std::string saveGoalFile(const UavGoal& goal, const std::string& path) {
  return runtime::writeFileAtomically(path, goalToJson(goal));
}

localization::GoalContents contentsOf(const UavGoal& goal) {
  localization::GoalContents contents;
  contents.camera = goal.camera;
  for (const auto& t : goal.targets) contents.target_ids.insert(t.target_id);
  return contents;
}

}  // namespace daisy::services::homography
