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

}  // namespace

const msg::TargetObservation* UavGoal::find(std::uint64_t target_id) const {
  for (const auto& t : targets)
    if (t.target_id == target_id) return &t;
  return nullptr;
}

UavGoalResult goalFromImages(const std::vector<cv::Mat>& images, const geometry::CameraModel& camera,
                             const std::string& source) {
  UavGoalResult out;
  vision::AprilTagDetector detector;
  std::map<std::uint64_t, std::vector<msg::TargetObservation>> seen;
  for (std::size_t i = 0; i < images.size(); ++i) {
    const vision::DetectionResult detected = detector.detect(images[i], camera);
    if (!detected.ok()) {
      out.error = source + ": image " + std::to_string(i + 1) + ": " + detected.reason;
      return out;
    }
    for (const auto& d : detected.detections)
      if (auto obs = runtime::observationOf(d)) seen[obs->target_id].push_back(std::move(*obs));
  }
  UavGoal goal;
  goal.camera = camera;
  goal.camera.distortion = {};  // the corners are undistorted
  goal.source = source + (images.size() > 1 ? " (" + std::to_string(images.size()) + " images)" : "");
  for (auto& [id, observations] : seen) {
    msg::TargetObservation mean = observations.front();
    const double n = static_cast<double>(observations.size());
    for (std::size_t k = 0; k < 8; ++k) {
      double sum = 0;
      for (const auto& o : observations) sum += o.corners_px[k];
      mean.corners_px[k] = sum / n;
    }
    for (std::size_t k = 0; k < 16; ++k) {
      double sum = 0;
      for (const auto& o : observations) sum += o.corner_covariance_px2[k];
      mean.corner_covariance_px2[k] = sum / (n * n);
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
    targets.push_back({{"family", t.family}, {"code", t.code}, {"corners_px", t.corners_px},
                       {"corner_covariance_px2", t.corner_covariance_px2}});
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
      msg::TargetObservation obs;
      obs.family = t.at("family").get<std::string>();
      obs.code = t.at("code").get<std::uint32_t>();
      obs.target_id = runtime::targetKey(obs.family, obs.code);
      obs.corners_px = t.at("corners_px").get<std::array<double, 8>>();
      obs.corner_covariance_px2 = t.at("corner_covariance_px2").get<std::array<double, 16>>();
      for (double v : obs.corners_px)
        if (!std::isfinite(v)) {
          out.error = source_name + ": target " + std::to_string(obs.code) + ": corners_px must be finite";
          return out;
        }
      goal.targets.push_back(std::move(obs));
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
