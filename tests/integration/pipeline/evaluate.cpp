// pipeline_evaluate: compares a `daisy demo` report (or the same shape built from probe output) with
// the scenario's truth (common/scenario/truth.hpp) and prints one JSON object:
//   {"vehicles": {NAME: {"poses", "coasted", "position_rmse_m", "position_max_m", "yaw_rmse_deg", "yaw_max_deg"}},
//    "targets": {NAME: {"surveyed", "reported", "status", "observations", "position_error_m",
//                       "rotation_error_deg"}},
//    "unmatched_poses": N, "unmatched_targets": [ids...]}
// A report's vehicle and target "id" may be a name (string) or a daisy id (number: stableId(vehicle
// name), targetKey(family, code)); both are accepted. Pose "t" is scenario time (s).
//
//   pipeline_evaluate --scenario FILE --report FILE [--skip-before-s T]
//   pipeline_evaluate --scenario FILE --truth-report STEP_S   (prints a report of the truth itself:
//       every vehicle's pose every STEP_S and every target, for the evaluator's own test)

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "runtime/ids.hpp"
#include "scenario/loader.hpp"
#include "scenario/truth.hpp"

namespace {

using nlohmann::json;
namespace sc = daisy::scenario;

double yawOf(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

double wrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

std::uint64_t targetIdOf(const sc::Target& t) {
  if (t.family == sc::TargetFamily::kAprilTag36h11) {
    return daisy::runtime::targetKey(daisy::runtime::kAprilTagFamily, static_cast<std::uint32_t>(t.code));
  }
  return daisy::runtime::targetKey(daisy::runtime::kColourFamily, static_cast<std::uint32_t>(t.colour));
}

template <class Named>
const Named* findByJsonId(const std::vector<Named>& items, const json& id,
                          const std::function<std::uint64_t(const Named&)>& numeric_id) {
  for (const auto& item : items) {
    if (id.is_string() && id.get<std::string>() == item.id) return &item;
    if (id.is_number_unsigned() && id.get<std::uint64_t>() == numeric_id(item)) return &item;
    if (id.is_number_integer() && static_cast<std::uint64_t>(id.get<std::int64_t>()) == numeric_id(item)) return &item;
  }
  return nullptr;
}

Eigen::Isometry3d poseOf(const json& position, const json& q_wxyz) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(position.at(0).get<double>(), position.at(1).get<double>(),
                                    position.at(2).get<double>());
  Eigen::Quaterniond q(q_wxyz.at(0).get<double>(), q_wxyz.at(1).get<double>(), q_wxyz.at(2).get<double>(),
                       q_wxyz.at(3).get<double>());
  T.linear() = q.normalized().toRotationMatrix();
  return T;
}

int fail(const std::string& problem) {
  std::fprintf(stderr, "pipeline_evaluate: %s\n", problem.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string scenario_path, report_path;
  double skip_before_s = -1e300;
  double truth_step_s = 0.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string arg = argv[i], value = argv[i + 1];
    if (arg == "--scenario") scenario_path = value;
    else if (arg == "--report") report_path = value;
    else if (arg == "--skip-before-s") skip_before_s = std::stod(value);
    else if (arg == "--truth-report") truth_step_s = std::stod(value);
    else return fail("unknown option " + arg);
  }
  if (!scenario_path.empty() && truth_step_s > 0) {
    const auto loaded = sc::loadScenario(scenario_path);
    if (!loaded.ok()) return fail(loaded.message());
    json out{{"scenario", loaded.scenario->name}, {"dds", "none"}, {"poses", json::array()}, {"targets", json::array()}};
    auto position = [](const Eigen::Isometry3d& T) {
      return json::array({T.translation().x(), T.translation().y(), T.translation().z()});
    };
    auto quaternion = [](const Eigen::Isometry3d& T) {
      const Eigen::Quaterniond q(T.linear());
      return json::array({q.w(), q.x(), q.y(), q.z()});
    };
    for (const auto& v : loaded.scenario->vehicles) {
      for (double t = v.trajectory.front().t_s; t <= v.trajectory.back().t_s; t += truth_step_s) {
        const auto T = sc::vehiclePoseAt(v, t);
        out["poses"].push_back({{"t", t}, {"vehicle", v.id}, {"position", position(T)},
                                {"quaternion_wxyz", quaternion(T)}, {"method", "truth"}});
      }
    }
    for (const auto& t : loaded.scenario->targets) {
      out["targets"].push_back({{"id", targetIdOf(t)}, {"position", position(t.T_G_T)},
                                {"quaternion_wxyz", quaternion(t.T_G_T)},
                                {"status", t.surveyed ? "surveyed" : "chained"}, {"observations", 1}});
    }
    std::printf("%s\n", out.dump().c_str());
    return 0;
  }
  if (scenario_path.empty() || report_path.empty()) {
    return fail("usage: pipeline_evaluate --scenario FILE --report FILE [--skip-before-s T]");
  }
  const auto loaded = sc::loadScenario(scenario_path);
  if (!loaded.ok()) return fail(loaded.message());
  const sc::Scenario& scenario = *loaded.scenario;
  json report;
  try {
    std::ifstream in(report_path);
    if (!in) return fail(report_path + ": cannot read");
    in >> report;
  } catch (const std::exception& e) {
    return fail(report_path + ": " + e.what());
  }

  struct Acc {
    int n = 0;
    int coasted = 0;  ///< poses with status coasted, not in the errors
    double sum_p2 = 0, max_p = 0, sum_y2 = 0, max_y = 0;
  };
  std::map<std::string, Acc> acc;
  int unmatched_poses = 0;
  const std::function<std::uint64_t(const sc::Vehicle&)> vehicle_id = [](const sc::Vehicle& v) {
    return daisy::runtime::stableId(v.id);
  };
  for (const auto& pose : report.value("poses", json::array())) {
    const sc::Vehicle* vehicle = findByJsonId(scenario.vehicles, pose.at("vehicle"), vehicle_id);
    if (!vehicle) {
      ++unmatched_poses;
      continue;
    }
    const double t = pose.at("t").get<double>();
    if (t < skip_before_s) continue;
    if (pose.contains("coasted_s")) {  // no target in view: counted apart
      ++acc[vehicle->id].coasted;
      continue;
    }
    const Eigen::Isometry3d T_est = poseOf(pose.at("position"), pose.at("quaternion_wxyz"));
    const Eigen::Isometry3d T_true = sc::vehiclePoseAt(*vehicle, t);
    const double dp = (T_est.translation() - T_true.translation()).norm();
    const double dy = std::abs(wrapAngle(yawOf(T_est.linear()) - yawOf(T_true.linear()))) * 180.0 / M_PI;
    Acc& a = acc[vehicle->id];
    ++a.n;
    a.sum_p2 += dp * dp;
    a.sum_y2 += dy * dy;
    a.max_p = std::max(a.max_p, dp);
    a.max_y = std::max(a.max_y, dy);
  }
  json out;
  out["vehicles"] = json::object();
  for (const auto& [name, a] : acc) {
    out["vehicles"][name] = {{"poses", a.n},
                             {"coasted", a.coasted},
                             {"position_rmse_m", std::sqrt(a.sum_p2 / std::max(a.n, 1))},
                             {"position_max_m", a.max_p},
                             {"yaw_rmse_deg", std::sqrt(a.sum_y2 / std::max(a.n, 1))},
                             {"yaw_max_deg", a.max_y}};
  }
  out["unmatched_poses"] = unmatched_poses;

  out["targets"] = json::object();
  for (const auto& t : scenario.targets) {
    out["targets"][t.id] = {{"surveyed", t.surveyed}, {"reported", false}, {"daisy_id", targetIdOf(t)},
                            {"code", t.code}};
  }
  json unmatched_targets = json::array();
  const std::function<std::uint64_t(const sc::Target&)> target_id = targetIdOf;
  for (const auto& rt : report.value("targets", json::array())) {
    const sc::Target* target = findByJsonId(scenario.targets, rt.at("id"), target_id);
    if (!target) {
      unmatched_targets.push_back(rt.at("id"));
      continue;
    }
    const Eigen::Isometry3d T_est = poseOf(rt.at("position"), rt.at("quaternion_wxyz"));
    const Eigen::Isometry3d& T_true = target->T_G_T;
    const double dp = (T_est.translation() - T_true.translation()).norm();
    const double dr =
        Eigen::AngleAxisd(T_est.linear().transpose() * T_true.linear()).angle() * 180.0 / M_PI;
    json& o = out["targets"][target->id];
    o["reported"] = true;
    o["status"] = rt.value("status", "");
    o["observations"] = rt.value("observations", 0);
    o["position_error_m"] = dp;
    o["rotation_error_deg"] = dr;
  }
  out["unmatched_targets"] = unmatched_targets;
  std::printf("%s\n", out.dump(1).c_str());
  return 0;
}
