#include "scenario/loader.hpp"

#include <cstdio>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <vector>

#include "scenario.pb.h"
#include "scenario/truth.hpp"

namespace daisy::scenario {
namespace {

namespace pb = google::protobuf;
using Json =
    nlohmann::ordered_json;  // keeps the file's key order, so the first error is the first in the file

constexpr double kUnitQuaternionTolerance = 1e-6;
constexpr int kAprilTag36h11Codes = 587;

/// Thrown inside this file only; parseScenario turns it into a result.
struct FieldError {
  std::string field;
  std::string problem;
};

[[noreturn]] void fail(const std::string& field, const std::string& problem) {
  throw FieldError{field, problem};
}

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string indexed(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

std::string number(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

// ---- Structure: every key known to the schema, every value of the schema's JSON type. ----

void checkObject(const Json& object, const pb::Descriptor& descriptor, const std::string& path);

void checkValue(const Json& value, const pb::FieldDescriptor& field, const std::string& path) {
  switch (field.cpp_type()) {
    case pb::FieldDescriptor::CPPTYPE_DOUBLE:
    case pb::FieldDescriptor::CPPTYPE_FLOAT:
      if (!value.is_number()) fail(path, "must be a number");
      return;
    case pb::FieldDescriptor::CPPTYPE_INT32:
      if (!value.is_number_integer()) fail(path, "must be an integer");
      if (value.is_number_unsigned() ? value.get<std::uint64_t>() > std::numeric_limits<std::int32_t>::max()
                                     : value.get<std::int64_t>() < std::numeric_limits<std::int32_t>::min())
        fail(path, "out of range");
      return;
    case pb::FieldDescriptor::CPPTYPE_UINT64:
      if (!value.is_number_unsigned()) fail(path, "must be a non-negative integer");
      return;
    case pb::FieldDescriptor::CPPTYPE_BOOL:
      if (!value.is_boolean()) fail(path, "must be true or false");
      return;
    case pb::FieldDescriptor::CPPTYPE_STRING:
      if (!value.is_string()) fail(path, "must be a string");
      return;
    case pb::FieldDescriptor::CPPTYPE_MESSAGE:
      checkObject(value, *field.message_type(), path);
      return;
    default:
      fail(path, "field type not supported by the loader");
  }
}

void checkObject(const Json& object, const pb::Descriptor& descriptor, const std::string& path) {
  if (!object.is_object()) fail(path, "must be an object");
  for (const auto& [key, value] : object.items()) {
    const std::string field_path = join(path, key);
    const pb::FieldDescriptor* field = descriptor.FindFieldByName(key);
    if (field == nullptr) fail(field_path, "unknown field");
    if (field->is_repeated()) {
      if (!value.is_array()) fail(field_path, "must be an array");
      for (std::size_t i = 0; i < value.size(); ++i) checkValue(value[i], *field, indexed(field_path, i));
    } else {
      checkValue(value, *field, field_path);
    }
  }
}

// ---- Meaning: ranges, presence, uniqueness. ----

/// 0.9, 1e+07: a range bound as a reader writes it.
std::string shortNumber(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

void requireFinite(double value, const std::string& path) {
  if (!std::isfinite(value)) fail(path, "must be finite");
}

void requirePositive(double value, const std::string& path) {
  requireFinite(value, path);
  if (!(value > 0)) fail(path, "must be > 0");
}

Eigen::Vector3d toPosition(const pb::RepeatedField<double>& values, const std::string& path) {
  if (values.size() != 3) fail(path, "must have 3 values, has " + std::to_string(values.size()));
  for (int i = 0; i < 3; ++i) requireFinite(values[i], indexed(path, static_cast<std::size_t>(i)));
  return {values[0], values[1], values[2]};
}

Eigen::Quaterniond toQuaternion(const pb::RepeatedField<double>& values, const std::string& path) {
  if (values.size() != 4) fail(path, "must have 4 values (w, x, y, z), has " + std::to_string(values.size()));
  for (int i = 0; i < 4; ++i) requireFinite(values[i], indexed(path, static_cast<std::size_t>(i)));
  Eigen::Quaterniond q(values[0], values[1], values[2], values[3]);
  if (std::abs(q.norm() - 1.0) > kUnitQuaternionTolerance)
    fail(path, "must be a unit quaternion within 1e-6 (norm " + number(q.norm()) + ")");
  return q.normalized();
}

Pose toPose(const proto::Pose& pose, const std::string& path) {
  Pose T = Pose::Identity();
  T.translation() = toPosition(pose.position(), join(path, "position"));
  T.linear() = toQuaternion(pose.quaternion_wxyz(), join(path, "quaternion_wxyz")).toRotationMatrix();
  return T;
}

Target toTarget(const proto::Target& in, const std::string& path) {
  Target out;
  if (in.id().empty()) fail(join(path, "id"), "must be a non-empty string");
  out.id = in.id();
  const std::string family = join(path, "family");
  if (in.family() == "apriltag36h11") {
    out.family = TargetFamily::kAprilTag36h11;
    if (!in.has_code()) fail(join(path, "code"), "missing (required for family apriltag36h11)");
    if (in.code() < 0 || in.code() >= kAprilTag36h11Codes)
      fail(join(path, "code"), "must be in 0.." + std::to_string(kAprilTag36h11Codes - 1));
    out.code = in.code();
    if (!in.has_size_m()) fail(join(path, "size_m"), "missing (required for family apriltag36h11)");
    requirePositive(in.size_m(), join(path, "size_m"));
    out.width_m = out.height_m = in.size_m();
    if (in.has_width_m()) fail(join(path, "width_m"), "not allowed for family apriltag36h11 (use size_m)");
    if (in.has_height_m()) fail(join(path, "height_m"), "not allowed for family apriltag36h11 (use size_m)");
    if (in.has_colour()) fail(join(path, "colour"), "not allowed for family apriltag36h11");
  } else if (in.family() == "rectangle") {
    out.family = TargetFamily::kRectangle;
    if (!in.has_colour()) fail(join(path, "colour"), "missing (required for family rectangle)");
    const auto colour = colourFromName(in.colour());
    if (!colour)
      fail(join(path, "colour"),
           "unknown colour \"" + in.colour() + "\" (red, green, blue, yellow, cyan, magenta, orange)");
    out.colour = *colour;
    if (!in.has_width_m()) fail(join(path, "width_m"), "missing (required for family rectangle)");
    requirePositive(in.width_m(), join(path, "width_m"));
    if (!in.has_height_m()) fail(join(path, "height_m"), "missing (required for family rectangle)");
    requirePositive(in.height_m(), join(path, "height_m"));
    out.width_m = in.width_m();
    out.height_m = in.height_m();
    if (in.has_code()) fail(join(path, "code"), "not allowed for family rectangle");
    if (in.has_size_m())
      fail(join(path, "size_m"), "not allowed for family rectangle (use width_m, height_m)");
  } else if (in.family().empty()) {
    fail(family, "missing (apriltag36h11 or rectangle)");
  } else {
    fail(family, "unknown family \"" + in.family() + "\" (apriltag36h11 or rectangle)");
  }
  if (!in.has_pose()) fail(join(path, "pose"), "missing");
  out.T_G_T = toPose(in.pose(), join(path, "pose"));
  out.surveyed = in.surveyed();
  out.mounted_on = in.mounted_on();
  if (out.mounted()) {
    if (out.surveyed) fail(join(path, "surveyed"), "a target mounted on a vehicle cannot be surveyed");
    out.T_V_T = out.T_G_T;  // placed in G once the vehicles are read
  }
  return out;
}

geometry::CameraModel toIntrinsics(const proto::Intrinsics& in, const std::string& path) {
  geometry::CameraModel out;
  if (!in.has_width()) fail(join(path, "width"), "missing");
  if (in.width() <= 0) fail(join(path, "width"), "must be > 0");
  if (!in.has_height()) fail(join(path, "height"), "missing");
  if (in.height() <= 0) fail(join(path, "height"), "must be > 0");
  out.width_px = in.width();
  out.height_px = in.height();
  if (!in.has_fx()) fail(join(path, "fx"), "missing");
  requirePositive(in.fx(), join(path, "fx"));
  if (!in.has_fy()) fail(join(path, "fy"), "missing");
  requirePositive(in.fy(), join(path, "fy"));
  if (!in.has_cx()) fail(join(path, "cx"), "missing");
  requireFinite(in.cx(), join(path, "cx"));
  if (!in.has_cy()) fail(join(path, "cy"), "missing");
  requireFinite(in.cy(), join(path, "cy"));
  out.fx = in.fx();
  out.fy = in.fy();
  out.cx = in.cx();
  out.cy = in.cy();
  const std::string distortion = join(path, "distortion");
  if (in.distortion_size() != 0 && in.distortion_size() != 5)
    fail(distortion, "must have 5 values (k1, k2, p1, p2, k3), has " + std::to_string(in.distortion_size()));
  for (int i = 0; i < in.distortion_size(); ++i) {
    requireFinite(in.distortion(i), indexed(distortion, static_cast<std::size_t>(i)));
    out.distortion[static_cast<std::size_t>(i)] = in.distortion(i);
  }
  return out;
}

Camera toCamera(const proto::Camera& in, const std::string& path) {
  Camera out;
  if (in.id().empty()) fail(join(path, "id"), "must be a non-empty string");
  out.id = in.id();
  if (!in.has_rate_hz()) fail(join(path, "rate_hz"), "missing");
  requirePositive(in.rate_hz(), join(path, "rate_hz"));
  out.rate_hz = in.rate_hz();
  if (!in.has_intrinsics()) fail(join(path, "intrinsics"), "missing");
  out.intrinsics = toIntrinsics(in.intrinsics(), join(path, "intrinsics"));
  if (!in.has_t_v_c()) fail(join(path, "T_V_C"), "missing");
  out.T_V_C = toPose(in.t_v_c(), join(path, "T_V_C"));
  return out;
}

Waypoint toWaypoint(const proto::Waypoint& in, VehicleKind kind, const std::string& path) {
  Waypoint out;
  if (!in.has_t()) fail(join(path, "t"), "missing");
  requireFinite(in.t(), join(path, "t"));
  out.t_s = in.t();
  out.position_G = toPosition(in.position(), join(path, "position"));
  if (kind == VehicleKind::kGround && out.position_G.z() != 0.0)
    fail(indexed(join(path, "position"), 2), "must be 0 for a ground vehicle (its origin is on the floor)");
  const bool has_quaternion = in.quaternion_wxyz_size() > 0;
  if (in.has_yaw_deg() && has_quaternion) fail(path, "give yaw_deg or quaternion_wxyz, not both");
  if (in.has_yaw_deg()) {
    requireFinite(in.yaw_deg(), join(path, "yaw_deg"));
    out.yaw_rad = in.yaw_deg() * M_PI / 180.0;
  } else if (has_quaternion) {
    if (kind == VehicleKind::kGround)
      fail(join(path, "quaternion_wxyz"), "not allowed for a ground vehicle (use yaw_deg)");
    out.q_G_V = toQuaternion(in.quaternion_wxyz(), join(path, "quaternion_wxyz"));
  } else {
    fail(join(path, "yaw_deg"), "missing (or quaternion_wxyz for an air vehicle)");
  }
  return out;
}

WheelOdometry toWheelOdometry(const proto::WheelOdometry& in, const std::string& path) {
  WheelOdometry out;
  const auto take = [&](bool has, double value, const char* field, double& into) {
    if (!has) return;
    requireFinite(value, join(path, field));
    if (value < 0) fail(join(path, field), "must be >= 0");
    into = value;
  };
  take(in.has_linear_sigma_mps(), in.linear_sigma_mps(), "linear_sigma_mps", out.linear_sigma_mps);
  take(in.has_linear_sigma_fraction(), in.linear_sigma_fraction(), "linear_sigma_fraction", out.linear_sigma_fraction);
  take(in.has_angular_sigma_radps(), in.angular_sigma_radps(), "angular_sigma_radps", out.angular_sigma_radps);
  take(in.has_angular_sigma_fraction(), in.angular_sigma_fraction(), "angular_sigma_fraction",
       out.angular_sigma_fraction);
  take(in.has_angular_sigma_per_m(), in.angular_sigma_per_m(), "angular_sigma_per_m", out.angular_sigma_per_m);
  out.seed = in.seed();
  return out;
}

Vehicle toVehicle(const proto::Vehicle& in, const std::string& path, std::set<std::string>& camera_ids) {
  Vehicle out;
  if (in.id().empty()) fail(join(path, "id"), "must be a non-empty string");
  out.id = in.id();
  if (in.kind() == "ground") {
    out.kind = VehicleKind::kGround;
  } else if (in.kind() == "air") {
    out.kind = VehicleKind::kAir;
  } else if (in.kind().empty()) {
    fail(join(path, "kind"), "missing (ground or air)");
  } else {
    fail(join(path, "kind"), "unknown kind \"" + in.kind() + "\" (ground or air)");
  }
  for (int i = 0; i < in.cameras_size(); ++i) {
    const std::string camera_path = indexed(join(path, "cameras"), static_cast<std::size_t>(i));
    out.cameras.push_back(toCamera(in.cameras(i), camera_path));
    if (!camera_ids.insert(out.cameras.back().id).second)
      fail(join(camera_path, "id"), "duplicate camera id \"" + out.cameras.back().id + "\"");
  }
  const std::string trajectory = join(path, "trajectory");
  if (in.trajectory_size() == 0) fail(trajectory, "must have at least one waypoint");
  for (int i = 0; i < in.trajectory_size(); ++i) {
    const std::string waypoint_path = indexed(trajectory, static_cast<std::size_t>(i));
    Waypoint waypoint = toWaypoint(in.trajectory(i), out.kind, waypoint_path);
    if (!out.trajectory.empty()) {
      const Waypoint& previous = out.trajectory.back();
      if (!(waypoint.t_s > previous.t_s))
        fail(join(waypoint_path, "t"),
             "must be greater than the previous waypoint's t (" + number(previous.t_s) + ")");
      if (waypoint.yaw_rad.has_value() != previous.yaw_rad.has_value())
        fail(waypoint_path, "all waypoints of a trajectory must give yaw_deg, or all quaternion_wxyz");
    }
    out.trajectory.push_back(waypoint);
  }
  if (in.has_desired_pose()) {
    if (out.kind != VehicleKind::kAir) fail(join(path, "desired_pose"), "only allowed for an air vehicle");
    out.desired_pose = toPose(in.desired_pose(), join(path, "desired_pose"));
  }
  if (in.commanded()) {
    if (out.kind != VehicleKind::kAir) fail(join(path, "commanded"), "only allowed for an air vehicle");
    if (!out.desired_pose) fail(join(path, "desired_pose"), "missing (required for a commanded vehicle)");
    if (out.trajectory.size() != 1)
      fail(trajectory, "a commanded vehicle has exactly one waypoint (where it starts)");
    out.commanded = true;
  }
  if (in.has_tilt_noise_deg()) {
    if (!out.commanded) fail(join(path, "tilt_noise_deg"), "only allowed for a commanded vehicle");
    requireFinite(in.tilt_noise_deg(), join(path, "tilt_noise_deg"));
    if (in.tilt_noise_deg() < 0) fail(join(path, "tilt_noise_deg"), "must be >= 0");
    out.tilt_noise_rad = in.tilt_noise_deg() * M_PI / 180.0;
  }
  if (in.has_odometry()) {
    const std::string odometry = join(path, "odometry");
    if (out.kind != VehicleKind::kGround) fail(odometry, "only allowed for a ground vehicle");
    out.odometry = toWheelOdometry(in.odometry(), odometry);
  }
  return out;
}

Noise toNoise(const proto::Noise& in, const std::string& path) {
  Noise out;
  if (in.has_intensity_sigma()) {
    requireFinite(in.intensity_sigma(), join(path, "intensity_sigma"));
    if (in.intensity_sigma() < 0) fail(join(path, "intensity_sigma"), "must be >= 0");
    out.intensity_sigma = in.intensity_sigma();
  }
  if (in.has_blur_sigma_px()) {
    requireFinite(in.blur_sigma_px(), join(path, "blur_sigma_px"));
    if (in.blur_sigma_px() < 0) fail(join(path, "blur_sigma_px"), "must be >= 0");
    out.blur_sigma_px = in.blur_sigma_px();
  }
  const auto ranged = [&](bool has, double value, double low, double high, const char* field, double& into) {
    if (!has) return;
    requireFinite(value, join(path, field));
    if (value < low || value > high)
      fail(join(path, field), "must be in " + shortNumber(low) + ".." + shortNumber(high));
    into = value;
  };
  ranged(in.has_exposure_s(), in.exposure_s(), 0, 1, "exposure_s", out.effects.exposure_s);
  ranged(in.has_defocus_radius_px(), in.defocus_radius_px(), 0, 20, "defocus_radius_px", out.effects.defocus_radius_px);
  ranged(in.has_vignetting(), in.vignetting(), 0, 0.9, "vignetting", out.effects.vignetting);
  ranged(in.has_illumination_gradient(), in.illumination_gradient(), 0, 0.9, "illumination_gradient",
         out.effects.illumination_gradient);
  ranged(in.has_full_well_electrons(), in.full_well_electrons(), 0, 1e7, "full_well_electrons",
         out.effects.full_well_electrons);
  ranged(in.has_read_noise(), in.read_noise(), 0, 100, "read_noise", out.effects.read_noise);
  if (in.has_demosaicing()) {
    const auto demosaicing = demosaicingFromName(in.demosaicing());
    if (!demosaicing) fail(join(path, "demosaicing"), "must be one of none, bilinear, edge_aware");
    out.effects.demosaicing = *demosaicing;
  }
  if (in.has_jpeg_quality()) {
    if (in.jpeg_quality() < 0 || in.jpeg_quality() > 100) fail(join(path, "jpeg_quality"), "must be in 0..100");
    out.effects.jpeg_quality = in.jpeg_quality();
  }
  out.seed = in.seed();
  return out;
}

Scenario toScenario(const proto::Scenario& in) {
  Scenario out;
  if (in.name().empty()) fail("name", "must be a non-empty string");
  out.name = in.name();
  std::set<std::string> target_ids;
  for (int i = 0; i < in.targets_size(); ++i) {
    const std::string path = indexed("targets", static_cast<std::size_t>(i));
    out.targets.push_back(toTarget(in.targets(i), path));
    if (!target_ids.insert(out.targets.back().id).second)
      fail(join(path, "id"), "duplicate target id \"" + out.targets.back().id + "\"");
  }
  std::set<std::string> vehicle_ids;
  std::set<std::string> camera_ids;
  for (int i = 0; i < in.vehicles_size(); ++i) {
    const std::string path = indexed("vehicles", static_cast<std::size_t>(i));
    out.vehicles.push_back(toVehicle(in.vehicles(i), path, camera_ids));
    if (!vehicle_ids.insert(out.vehicles.back().id).second)
      fail(join(path, "id"), "duplicate vehicle id \"" + out.vehicles.back().id + "\"");
  }
  for (std::size_t i = 0; i < out.targets.size(); ++i) {
    Target& target = out.targets[i];
    if (!target.mounted()) continue;
    const auto vehicle = std::find_if(out.vehicles.begin(), out.vehicles.end(),
                                      [&](const Vehicle& v) { return v.id == target.mounted_on; });
    if (vehicle == out.vehicles.end())
      fail(join(indexed("targets", i), "mounted_on"), "no vehicle \"" + target.mounted_on + "\"");
    target.T_G_T = vehiclePoseAt(*vehicle, vehicle->trajectory.front().t_s) * target.T_V_T;
  }
  if (in.has_noise()) out.noise = toNoise(in.noise(), "noise");
  if (in.has_reference_camera_pose())
    out.reference_camera_pose = toPose(in.reference_camera_pose(), "reference_camera_pose");
  return out;
}

}  // namespace

std::string ScenarioLoadResult::message() const {
  if (ok()) return {};
  return field.empty() ? file + ": " + problem : file + ": " + field + ": " + problem;
}

ScenarioLoadResult parseScenario(const std::string& json_text, const std::string& source_name) {
  ScenarioLoadResult result;
  result.file = source_name;
  Json json;
  // JSON allows repeated keys and parsers disagree on which one wins: reject them.
  std::vector<std::set<std::string>> keys_per_object;
  std::string duplicate_key;
  const Json::parser_callback_t find_duplicates = [&](int, Json::parse_event_t event, Json& parsed) {
    if (event == Json::parse_event_t::object_start)
      keys_per_object.emplace_back();
    else if (event == Json::parse_event_t::object_end && !keys_per_object.empty())
      keys_per_object.pop_back();
    else if (event == Json::parse_event_t::key && !keys_per_object.empty() &&
             !keys_per_object.back().insert(parsed.get<std::string>()).second && duplicate_key.empty())
      duplicate_key = parsed.get<std::string>();
    return true;
  };
  try {
    json = Json::parse(json_text, find_duplicates);
  } catch (const Json::exception& error) {
    // A syntax error (parse_error) or a number no double holds, such as 1e400 (out_of_range). nlohmann's
    // text names line and column: "[json.exception.parse_error.101] parse error at line 3, ..."
    const std::string what = error.what();
    const auto pos = what.find("] ");
    result.problem = "invalid JSON: " + (pos == std::string::npos ? what : what.substr(pos + 2));
    return result;
  }
  if (!duplicate_key.empty()) {
    result.problem = "invalid JSON: key \"" + duplicate_key + "\" appears twice in one object";
    return result;
  }
  try {
    checkObject(json, *proto::Scenario::descriptor(), "");
    proto::Scenario message;
    pb::util::JsonParseOptions options;
    options.ignore_unknown_fields = false;
    const auto status = pb::util::JsonStringToMessage(json_text, &message, options);
    if (!status.ok()) fail("", std::string(status.message()));
    result.scenario = toScenario(message);
  } catch (const FieldError& error) {
    result.field = error.field;
    result.problem = error.problem;
  } catch (const std::exception& error) {
    // Whatever else a value can make a library throw is still one line about the file, not an abort.
    result.problem = error.what();
  }
  return result;
}

ScenarioLoadResult loadScenario(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    ScenarioLoadResult result;
    result.file = path;
    result.problem = "cannot open file";
    return result;
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parseScenario(text.str(), path);
}

}  // namespace daisy::scenario
