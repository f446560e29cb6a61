#include "scenario/generator.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>
#include <vector>

#include "geometry/rotation.hpp"
#include "scenario/loader.hpp"
#include "scenario/truth.hpp"

namespace daisy::scenario {
namespace {

using Json = nlohmann::ordered_json;
constexpr double kDeg = M_PI / 180.0;
/// A tag must be at least this many pixels across in the views that calibrate it.
constexpr double kMinTagPx = 28.0;
constexpr int kMaxDraws = 200;

/// Uniform draws from the raw 64-bit output of mt19937_64, which the C++ standard fixes; its
/// distributions are not, so they would make other files on other standard libraries.
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : engine_(seed) {}
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(engine_() >> 11) * 0x1.0p-53;
  }
  int integer(int lo, int hi) {  // [lo, hi]
    return lo + static_cast<int>(engine_() % static_cast<std::uint64_t>(hi - lo + 1));
  }
  bool chance(double p) { return uniform(0, 1) < p; }
  Eigen::Vector3d horizontalAxis() {
    const double a = uniform(0, 2 * M_PI);
    return {std::cos(a), std::sin(a), 0};
  }

 private:
  std::mt19937_64 engine_;
};

double rounded(double v, double step) { return std::round(v / step) * step; }

Json vec(const Eigen::Vector3d& p) { return Json::array({rounded(p.x(), 1e-4), rounded(p.y(), 1e-4), rounded(p.z(), 1e-4)}); }

Json quaternion(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q = geometry::unitQuaternion(R);
  return Json::array({rounded(q.w(), 1e-9), rounded(q.x(), 1e-9), rounded(q.y(), 1e-9), rounded(q.z(), 1e-9)});
}

Json pose(const Eigen::Vector3d& p, const Eigen::Matrix3d& R) { return Json{{"position", vec(p)}, {"quaternion_wxyz", quaternion(R)}}; }

Eigen::Matrix3d rotX(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(); }
Eigen::Matrix3d rotY(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); }

struct DrawnCamera {
  Json json;
  double f_px = 0;          ///< focal length
  double min_fov_rad = 0;   ///< the smaller of the two fields of view
  double min_side_px = 0;   ///< the image's shorter side
  double height_m = 0;      ///< above the floor
  double tilt_rad = 0;      ///< toward the camera's side of the vehicle
};

Json intrinsics(Draw& d, int* width, int* height, double* f) {
  static constexpr int kSizes[][2] = {{640, 480}, {752, 480}, {800, 600}};
  const auto& size = kSizes[d.integer(0, 2)];
  *width = size[0];
  *height = size[1];
  const double hfov = d.uniform(60, 100) * kDeg;
  *f = rounded(0.5 * size[0] / std::tan(0.5 * hfov), 0.01);
  const double cx = rounded(0.5 * size[0] * (1 + d.uniform(-0.02, 0.02)), 0.01);
  const double cy = rounded(0.5 * size[1] * (1 + d.uniform(-0.02, 0.02)), 0.01);
  return Json{{"width", size[0]}, {"height", size[1]}, {"fx", *f}, {"fy", *f}, {"cx", cx}, {"cy", cy},
              {"distortion", Json::array({rounded(d.uniform(-0.25, 0.05), 1e-4), rounded(d.uniform(-0.05, 0.1), 1e-4),
                                          rounded(d.uniform(-1e-3, 1e-3), 1e-6), rounded(d.uniform(-1e-3, 1e-3), 1e-6), 0.0})}};
}

/// A camera looking up, tilted toward +x (side +1, the forward camera) or -x (side -1).
DrawnCamera groundCamera(Draw& d, const std::string& id, int rate_hz, int side) {
  DrawnCamera c;
  int width = 0, height = 0;
  Json K = intrinsics(d, &width, &height, &c.f_px);
  c.min_side_px = std::min(width, height);
  c.min_fov_rad = 2 * std::atan(0.5 * c.min_side_px / c.f_px);
  c.height_m = d.uniform(0.3, 0.8);
  c.tilt_rad = d.uniform(0, 35) * kDeg;
  // Optical z up, image x to the vehicle's right; then the tilt, a yaw of the mount and any turn of the
  // camera about its own axis.
  Eigen::Matrix3d R_up;
  R_up.col(0) = -Eigen::Vector3d::UnitY();
  R_up.col(2) = Eigen::Vector3d::UnitZ();
  R_up.col(1) = R_up.col(2).cross(R_up.col(0));
  const Eigen::Matrix3d R_V_C = geometry::yawRotation(d.uniform(-10, 10) * kDeg) * rotY(side * c.tilt_rad) * R_up *
                                Eigen::AngleAxisd(d.uniform(0, 2 * M_PI), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d p(side * d.uniform(0.05, 0.3), d.uniform(-0.05, 0.05), c.height_m);
  c.json = Json{{"id", id}, {"rate_hz", rate_hz}, {"intrinsics", K}, {"T_V_C", pose(p, R_V_C)}};
  return c;
}

/// Length along the aisle that a camera sees on a ceiling `distance_m` above it.
double footprint(const DrawnCamera& c, double distance_m) {
  const double far = std::min(c.tilt_rad + 0.5 * c.min_fov_rad, 80 * kDeg);
  return distance_m * (std::tan(far) - std::tan(c.tilt_rad - 0.5 * c.min_fov_rad));
}

struct Aisle {
  std::vector<Json> targets;
  double x_end = 0;  ///< the last tag's x
  double ceiling_distance_m = 0;  ///< from the highest camera
};

/// Tags along the aisle at y = lane_y from x = 0 (the surveyed first tag) on, codes from *next_code.
/// `fixed_count`: that many tags and no gap (one surveyed tag), instead of 7-12 drawn with a gap half the time.
Aisle drawAisle(Draw& d, const std::string& prefix, double lane_y, const std::vector<DrawnCamera>& cameras,
                int* next_code, std::optional<int> fixed_count = std::nullopt) {
  Aisle aisle;
  const double size = rounded(d.uniform(0.15, 0.4), 0.005);
  double f_min = 1e9, f_max = 0, cam_z = 0, tilt_max = 0, image_min = 1e9, spacing_limit = 1e9;
  for (const auto& c : cameras) {
    f_min = std::min(f_min, c.f_px);
    f_max = std::max(f_max, c.f_px);
    cam_z = std::max(cam_z, c.height_m);
    tilt_max = std::max(tilt_max, c.tilt_rad);
    image_min = std::min(image_min, c.min_side_px);
  }
  // Distance to the ceiling: the tag at least kMinTagPx seen slanted by the tilt, and at most 35 % of the
  // image across; within 1.0-2.9 m.
  const double d_hi = std::min(2.9, size * f_min * std::cos(tilt_max) / kMinTagPx);
  const double d_lo = std::max(1.0, size * f_max / (0.35 * image_min));
  const double distance = d.uniform(d_lo, std::max(d_lo, d_hi));
  aisle.ceiling_distance_m = distance;
  for (const auto& c : cameras) spacing_limit = std::min(spacing_limit, footprint(c, distance));
  const double spacing = std::max(1.6 * size, d.uniform(0.3, 0.5) * spacing_limit);
  const int count = fixed_count ? *fixed_count : d.integer(7, 12);
  const int gap_at = fixed_count ? -1 : d.chance(0.5) ? d.integer(3, count - 3) : -1;
  const int gap_length = fixed_count ? 0 : d.integer(2, 3);
  double x = 0;
  for (int i = 0; i < count; ++i) {
    if (i == gap_at) x += gap_length * spacing;
    const double z = cam_z + distance + d.uniform(-0.1, 0.1) * (i > 0);
    const Eigen::Matrix3d R_G_T = geometry::expSO3(d.horizontalAxis() * d.uniform(0, 15) * kDeg) * rotX(M_PI) *
                                  geometry::yawRotation(d.uniform(0, 2 * M_PI));
    char id[32];
    std::snprintf(id, sizeof id, "%s%02d", prefix.c_str(), i);
    aisle.targets.push_back(Json{{"id", id}, {"family", "apriltag36h11"}, {"code", (*next_code)++}, {"size_m", size},
                                 {"pose", pose({x, lane_y + d.uniform(-0.15, 0.15) * (i > 0), z}, R_G_T)},
                                 {"surveyed", i == 0 || i == gap_at}});
    aisle.x_end = x;
    x += spacing * d.uniform(0.85, 1.15);
  }
  return aisle;
}

/// Waypoints of a ground robot driving along y = lane_y from x_from to x_to (heading yaw_deg), from t,
/// with lateral and heading wobble; returns the time at the end.
double drive(Draw& d, Json& trajectory, double t, double x_from, double x_to, double lane_y, double yaw_deg, double speed) {
  const double length = std::abs(x_to - x_from);
  const int legs = std::max(1, static_cast<int>(std::ceil(length / 3.0)));
  for (int i = 1; i <= legs; ++i) {
    const double x = x_from + (x_to - x_from) * i / legs;
    t += length / legs / speed;
    const bool last = i == legs;
    trajectory.push_back(Json{{"t", rounded(t, 1e-3)},
                              {"position", vec({x, lane_y + (last ? 0.0 : d.uniform(-0.04, 0.04)), 0})},
                              {"yaw_deg", rounded(yaw_deg + (last ? 0.0 : d.uniform(-1.5, 1.5)), 1e-3)}});
  }
  return t;
}

double hold(Json& trajectory, double t, double seconds) {
  Json last = trajectory.back();
  last["t"] = rounded(t + seconds, 1e-3);
  trajectory.push_back(last);
  return t + seconds;
}

/// A robot that starts at x_start facing +x (heading 0) or -x (180), drives to x_turn and comes back by a
/// U-turn or by reversing.
Json aisleTrajectory(Draw& d, double t0, double x_start, double x_turn, double lane_y, bool facing_plus_x) {
  Json trajectory = Json::array();
  const double yaw0 = facing_plus_x ? 0.0 : 180.0;
  trajectory.push_back(Json{{"t", rounded(t0, 1e-3)}, {"position", vec({x_start, lane_y, 0})}, {"yaw_deg", yaw0}});
  double t = hold(trajectory, t0, 1.0);
  t = drive(d, trajectory, t, x_start, x_turn, lane_y, yaw0, d.uniform(0.2, 1.0));
  t = hold(trajectory, t, d.uniform(0.5, 1.5));
  double lane_back = lane_y, yaw_back = yaw0;
  if (d.chance(0.5)) {  // U-turn, to the left, in place or on a radius
    const double radius = d.chance(0.3) ? 0.0 : d.uniform(0.05, 0.3);
    const double rate = d.uniform(0.3, 1.0);
    const double direction = facing_plus_x ? 1.0 : -1.0;
    constexpr int kSteps = 8;
    for (int i = 1; i <= kSteps; ++i) {
      const double a = M_PI * i / kSteps;
      t += M_PI / kSteps / rate;
      const double x = x_turn + direction * radius * std::sin(a);
      const double y = lane_y + direction * radius * (1 - std::cos(a));
      trajectory.push_back(Json{{"t", rounded(t, 1e-3)}, {"position", vec({x, y, 0})}, {"yaw_deg", rounded(yaw0 + a / kDeg, 1e-3)}});
    }
    lane_back = lane_y + direction * 2 * radius;
    yaw_back = yaw0 + 180.0;
    t = hold(trajectory, t, d.uniform(0.2, 1.0));
  }
  t = drive(d, trajectory, t, x_turn, x_start, lane_back, yaw_back, d.uniform(0.2, 1.0));
  return trajectory;
}

/// x at which the forward camera looks at the first tag (x = 0).
double startX(const Json& fwd_camera, const DrawnCamera& fwd, double ceiling_distance) {
  const double cam_x = fwd_camera["T_V_C"]["position"][0].get<double>();
  return -(cam_x + ceiling_distance * std::tan(fwd.tilt_rad));
}

Json groundVehicle(Draw& d, const std::string& id, std::vector<DrawnCamera>* cameras) {
  const int rate = std::vector<int>{10, 15, 20, 30}[d.integer(0, 3)];
  cameras->push_back(groundCamera(d, id + "-fwd", rate, +1));
  cameras->push_back(groundCamera(d, id + "-rev", rate, -1));
  return Json{{"id", id}, {"kind", "ground"}, {"cameras", Json::array({cameras->at(0).json, cameras->at(1).json})}};
}

Json noise(Draw& d, std::uint64_t seed) {
  return Json{{"intensity_sigma", rounded(d.uniform(1, 8), 0.01)}, {"blur_sigma_px", rounded(d.uniform(0, 1.2), 0.01)},
              {"seed", seed}};
}

/// A real robot camera's image (vision/camera_effects.hpp): lens blur, defocus of a fixed-focus lens,
/// vignetting and uneven light, shot noise at an analog gain that puts a few thousand electrons at
/// white, read noise, MJPEG compression, and motion blur over the exposure.
Json realisticNoise(Draw& d, std::uint64_t seed) {
  return Json{{"blur_sigma_px", rounded(d.uniform(0.3, 0.8), 0.01)},
              {"exposure_s", rounded(d.uniform(0.004, 0.012), 1e-4)},
              {"defocus_radius_px", rounded(d.uniform(0.5, 1.5), 0.01)},
              {"vignetting", rounded(d.uniform(0.2, 0.5), 0.01)},
              {"illumination_gradient", rounded(d.uniform(0.1, 0.3), 0.01)},
              {"full_well_electrons", rounded(d.uniform(1500, 5000), 1.0)},
              {"read_noise", rounded(d.uniform(1, 3), 0.01)},
              {"jpeg_quality", d.integer(70, 92)},
              {"seed", seed}};
}

/// Wheel odometry of a few per cent of the distance driven (idl/scenario.proto, WheelOdometry).
Json odometry(Draw& d, std::uint64_t seed) {
  return Json{{"linear_sigma_mps", rounded(d.uniform(0.005, 0.02), 1e-4)},
              {"linear_sigma_fraction", rounded(d.uniform(0.02, 0.1), 1e-4)},
              {"angular_sigma_radps", rounded(d.uniform(0.002, 0.01), 1e-4)},
              {"angular_sigma_fraction", rounded(d.uniform(0.02, 0.1), 1e-4)},
              {"angular_sigma_per_m", rounded(d.uniform(0.01, 0.04), 1e-4)},
              {"seed", seed}};
}

Json aisleScenario(Draw& d, std::uint64_t seed) {
  int code = 0;
  std::vector<DrawnCamera> cameras;
  Json vehicle = groundVehicle(d, "wmr1", &cameras);
  const Aisle aisle = drawAisle(d, "a", 0.0, cameras, &code);
  const double x0 = startX(cameras[0].json, cameras[0], aisle.ceiling_distance_m);
  vehicle["trajectory"] = aisleTrajectory(d, 0.0, x0, aisle.x_end + 0.3, 0.0, true);
  return Json{{"name", "aisle-" + std::to_string(seed)}, {"targets", aisle.targets}, {"vehicles", Json::array({vehicle})},
              {"noise", noise(d, seed)}};
}

Json longAisleScenario(Draw& d, std::uint64_t seed) {
  int code = 0;
  std::vector<DrawnCamera> cameras;
  Json vehicle = groundVehicle(d, "wmr1", &cameras);
  const Aisle aisle = drawAisle(d, "a", 0.0, cameras, &code, kLongAisleTargets);
  const double x0 = startX(cameras[0].json, cameras[0], aisle.ceiling_distance_m);
  vehicle["trajectory"] = aisleTrajectory(d, 0.0, x0, aisle.x_end + 0.3, 0.0, true);
  return Json{{"name", "long-aisle-" + std::to_string(seed)}, {"targets", aisle.targets},
              {"vehicles", Json::array({vehicle})}, {"noise", realisticNoise(d, seed)}};
}

Json fleetScenario(Draw& d, std::uint64_t seed) {
  int code = 0;
  Json targets = Json::array(), vehicles = Json::array();
  const double lane1 = d.uniform(3.0, 4.0);
  std::vector<DrawnCamera> cam1, cam2, cam3;
  Json wmr1 = groundVehicle(d, "wmr1", &cam1);
  Json wmr2 = groundVehicle(d, "wmr2", &cam2);
  Json wmr3 = groundVehicle(d, "wmr3", &cam3);
  std::vector<DrawnCamera> aisle0_cameras = cam1;
  aisle0_cameras.insert(aisle0_cameras.end(), cam3.begin(), cam3.end());
  const Aisle a = drawAisle(d, "a", 0.0, aisle0_cameras, &code);
  const Aisle b = drawAisle(d, "b", lane1, cam2, &code);
  for (const auto& t : a.targets) targets.push_back(t);
  for (const auto& t : b.targets) targets.push_back(t);
  const double x1 = startX(cam1[0].json, cam1[0], a.ceiling_distance_m);
  wmr1["trajectory"] = aisleTrajectory(d, 0.0, x1, a.x_end + 0.3, 0.0, true);
  wmr2["trajectory"] = aisleTrajectory(d, d.uniform(0, 5), startX(cam2[0].json, cam2[0], b.ceiling_distance_m),
                                       b.x_end + 0.3, lane1, true);
  // wmr3 waits at the far end of aisle a, facing back, until wmr1 has driven the aisle once.
  double wmr1_turn = 0;
  for (const auto& w : wmr1["trajectory"])
    if (w["position"][0].get<double>() >= a.x_end + 0.3 - 1e-6) {
      wmr1_turn = w["t"].get<double>();
      break;
    }
  // Before its first waypoint a vehicle holds it: wmr3 is parked there from t = 0, its forward camera on
  // the aisle's last tag.
  wmr3["trajectory"] = aisleTrajectory(d, wmr1_turn + d.uniform(2, 6),
                                       a.x_end - startX(cam3[0].json, cam3[0], a.ceiling_distance_m), x1, 0.0, false);
  vehicles.push_back(wmr1);
  vehicles.push_back(wmr2);
  vehicles.push_back(wmr3);
  return Json{{"name", "fleet-" + std::to_string(seed)}, {"targets", targets}, {"vehicles", vehicles}, {"noise", noise(d, seed)}};
}

Json mothershipScenario(Draw& d, std::uint64_t seed) {
  Json targets = Json::array(), vehicles = Json::array();
  const double height = d.uniform(5, 8);
  // The UAV paper's reference object and drone targets have one shape (s_1i = s_2i).
  const double size = rounded(d.uniform(0.5, 0.9), 0.01);
  targets.push_back(Json{{"id", "ref"}, {"family", "apriltag36h11"}, {"code", 0}, {"size_m", size},
                         {"pose", pose({0, 0, 0}, Eigen::Matrix3d::Identity())}, {"surveyed", true}});
  int width = 0, image_height = 0;
  double f = 0;
  Json K = intrinsics(d, &width, &image_height, &f);
  const Eigen::Matrix3d R_V_C = rotX(M_PI) * geometry::yawRotation(d.uniform(0, 2 * M_PI));
  const int rate = std::vector<int>{15, 20, 30}[d.integer(0, 2)];
  Json mother{{"id", "mothership"}, {"kind", "air"},
              {"cameras", Json::array({Json{{"id", "mother-down"}, {"rate_hz", rate}, {"intrinsics", K},
                                            {"T_V_C", pose({0, 0, -0.2}, R_V_C)}}})}};
  Json trajectory = Json::array();
  for (int i = 0; i <= 5; ++i) {
    const Eigen::Matrix3d R = geometry::yawRotation(d.uniform(-8, 8) * kDeg) *
                              geometry::expSO3(d.horizontalAxis() * d.uniform(0, 2) * kDeg);
    const Eigen::Vector3d p = i == 0 ? Eigen::Vector3d(0, 0, height)
                                     : Eigen::Vector3d(d.uniform(-0.4, 0.4), d.uniform(-0.4, 0.4), height + d.uniform(-0.2, 0.2));
    trajectory.push_back(Json{{"t", 8 * i}, {"position", vec(p)}, {"quaternion_wxyz", quaternion(i == 0 ? Eigen::Matrix3d::Identity() : R)}});
  }
  mother["trajectory"] = trajectory;
  vehicles.push_back(mother);
  const int drones = d.integer(2, 3);
  const double tilt_noise = rounded(d.uniform(0, 1), 0.01);
  for (int i = 1; i <= drones; ++i) {
    const std::string id = "uav" + std::to_string(i);
    const Eigen::Vector3d start = Eigen::Vector3d(d.uniform(1, 2.5), 0, 0);
    const double bearing = 2 * M_PI * (i - 1) / drones + d.uniform(-0.5, 0.5);
    const Eigen::Vector3d start_G = geometry::yawRotation(bearing) * start + Eigen::Vector3d(0, 0, d.uniform(1, 2.5));
    // Each drone's goal in its own sector around the reference object, so that most ways there pass by it.
    const Eigen::Vector3d desired_G = geometry::yawRotation(bearing + d.uniform(-1, 1)) * Eigen::Vector3d(d.uniform(0.8, 1.8), 0, 0) +
                                      Eigen::Vector3d(0, 0, d.uniform(1.2, 2.2));
    Json drone{{"id", id}, {"kind", "air"}, {"commanded", true}, {"tilt_noise_deg", tilt_noise},
               {"trajectory", Json::array({Json{{"t", 0}, {"position", vec(start_G)},
                                                {"quaternion_wxyz", quaternion(geometry::yawRotation(d.uniform(-30, 30) * kDeg))}}})},
               {"desired_pose", pose(desired_G, geometry::yawRotation(d.uniform(-20, 20) * kDeg))}};
    vehicles.push_back(drone);
    targets.push_back(Json{{"id", id + "-tag"}, {"family", "apriltag36h11"}, {"code", i}, {"size_m", size},
                           {"pose", pose({0, 0, 0.05}, Eigen::Matrix3d::Identity())}, {"mounted_on", id}});
  }
  const Eigen::Matrix3d R_ref = geometry::yawRotation(d.uniform(-15, 15) * kDeg) * rotX(M_PI);
  return Json{{"name", "mothership-" + std::to_string(seed)}, {"targets", targets}, {"vehicles", vehicles},
              {"noise", noise(d, seed)},
              {"reference_camera_pose", pose({d.uniform(-0.3, 0.3), d.uniform(-0.3, 0.3), height - 0.2 + d.uniform(-0.2, 0.2)}, R_ref)}};
}

/// A mothership's tag must show a tilt of kMothershipTiltRad, the pose bound of the generated tests (no
/// published pose more than 2 deg off), as at least kMothershipTiltPx of change in its sides' lengths.
/// A tag s px across, tilted by θ, has its near side longer than its far side by about s²θ/f px (f the
/// focal length), and a single tag's tilt is no better than that difference is measured. 0.2 px is a
/// chosen margin, not a measured limit: it keeps the references of 30-45 px out of the layouts, whose
/// mothership poses were 4-10 deg off.
constexpr double kMothershipTiltRad = 2.0 * kDeg;
constexpr double kMothershipTiltPx = 0.2;

/// A target at its pose in G (a mounted one where its vehicle is at `T_G_V`).
bool sees(const geometry::CameraModel& K, const Pose& T_G_C, const Target& target, double min_px) {
  const auto seen = projectTarget(K, T_G_C, target);
  return seen.in_front && seen.facing && seen.inside_image && seen.min_side_px >= min_px;
}

/// Whether the target, seen from T_G_C, resolves a tilt of kMothershipTiltRad (see there).
bool resolvesTilt(const geometry::CameraModel& K, const Pose& T_G_C, const Target& target) {
  const double s = projectTarget(K, T_G_C, target).min_side_px;
  return s * s * kMothershipTiltRad / K.fx >= kMothershipTiltPx;
}

/// The image boxes of `targets` seen from T_G_C are apart by at least `margin_px` (no tag hides another).
bool apart(const geometry::CameraModel& K, const Pose& T_G_C, const std::vector<Target>& targets, double margin_px) {
  std::vector<Eigen::AlignedBox2d> boxes;
  for (const auto& t : targets) {
    Eigen::AlignedBox2d box;
    for (const auto& c : projectTarget(K, T_G_C, t).corners_px) box.extend(c);
    for (const auto& other : boxes) {
      Eigen::AlignedBox2d grown = other;
      grown.extend(other.min() - Eigen::Vector2d::Constant(margin_px));
      grown.extend(other.max() + Eigen::Vector2d::Constant(margin_px));
      if (grown.intersects(box)) return false;
    }
    boxes.push_back(box);
  }
  return true;
}

/// The targets of `s` with every mounted one where its vehicle is at `t_s` (or at its desired pose).
std::vector<Target> placedTargets(const Scenario& s, double t_s, bool desired) {
  std::vector<Target> out = s.targets;
  for (auto& t : out) {
    if (!t.mounted()) continue;
    for (const auto& v : s.vehicles)
      if (v.id == t.mounted_on) t.T_G_T = (desired ? *v.desired_pose : vehiclePoseAt(v, t_s)) * t.T_V_T;
  }
  return out;
}

/// The checks that make a drawn layout one daisy can be asked to localize in.
bool feasible(const Scenario& s, GeneratedKind kind) {
  if (kind == GeneratedKind::kMothership) {
    const Vehicle& mother = s.vehicles.front();
    const Camera& camera = mother.cameras.front();
    // No tag hides another: in the goal image (drones at their desired poses) and at the start.
    if (!s.reference_camera_pose || !apart(camera.intrinsics, *s.reference_camera_pose, placedTargets(s, 0, true), 20))
      return false;
    if (!apart(camera.intrinsics, cameraPoseAt(mother, camera, 0), placedTargets(s, 0, false), 20)) return false;
    const auto carried = [&](std::size_t i, const Pose& T_G_V) {  // drone i's tag with the drone at T_G_V
      Target at = s.targets[i];
      at.T_G_T = T_G_V * at.T_V_T;
      return at;
    };
    for (double t = 0; t <= mother.trajectory.back().t_s; t += 1.0) {
      const Pose T_G_C = cameraPoseAt(mother, camera, t);
      if (!sees(camera.intrinsics, T_G_C, s.targets.front(), kMinTagPx) ||
          !resolvesTilt(camera.intrinsics, T_G_C, s.targets.front()))
        return false;
      for (std::size_t i = 1; i < s.targets.size(); ++i) {
        const Vehicle& drone = s.vehicles.at(i);
        const Pose start = vehiclePoseAt(drone, 0);
        for (const Pose& T_G_V : {start, *drone.desired_pose}) {
          const Target at = carried(i, T_G_V);
          if (!sees(camera.intrinsics, T_G_C, at, kMinTagPx) || !resolvesTilt(camera.intrinsics, T_G_C, at)) return false;
        }
        // Nor does a drone hide the reference object on its way to its goal (the straight line between):
        // the paper's errors need F* in every image, and without them every drone holds where it is, the
        // one in front of F* too.
        const Eigen::Quaterniond q0(start.linear()), q1(drone.desired_pose->linear());
        for (double u = 0; u <= 1.0; u += 0.05) {
          Pose T_G_V = Pose::Identity();
          T_G_V.linear() = q0.slerp(u, q1).toRotationMatrix();
          T_G_V.translation() = (1 - u) * start.translation() + u * drone.desired_pose->translation();
          if (!apart(camera.intrinsics, T_G_C, {s.targets.front(), carried(i, T_G_V)}, 20)) return false;
        }
      }
    }
    if (s.reference_camera_pose && !sees(camera.intrinsics, *s.reference_camera_pose, s.targets.front(), kMinTagPx))
      return false;
    return true;
  }
  // Ground: every vehicle's first view holds a tag of the map it can start from (its aisle's surveyed tag,
  // or for a vehicle parked at the far end a tag another vehicle calibrates), and every tag that is not
  // surveyed is seen, kMinTagPx or larger, together with the tag before it in one image.
  for (const auto& vehicle : s.vehicles) {
    bool first_view = false;
    for (const auto& camera : vehicle.cameras) {
      const Pose T_G_C = cameraPoseAt(vehicle, camera, vehicle.trajectory.front().t_s);
      for (const auto& target : s.targets) first_view = first_view || sees(camera.intrinsics, T_G_C, target, kMinTagPx);
    }
    if (!first_view) return false;
  }
  for (std::size_t i = 1; i < s.targets.size(); ++i) {
    if (s.targets[i].surveyed || s.targets[i].id[0] != s.targets[i - 1].id[0]) continue;
    bool together = false;
    for (const auto& vehicle : s.vehicles) {
      for (double t = vehicle.trajectory.front().t_s; !together && t <= vehicle.trajectory.back().t_s; t += 0.1) {
        for (const auto& camera : vehicle.cameras) {
          const Pose T_G_C = cameraPoseAt(vehicle, camera, t);
          together = together || (sees(camera.intrinsics, T_G_C, s.targets[i], kMinTagPx) &&
                                  sees(camera.intrinsics, T_G_C, s.targets[i - 1], kMinTagPx));
        }
      }
    }
    if (!together) return false;
  }
  return true;
}

}  // namespace

const char* toString(GeneratedKind kind) {
  switch (kind) {
    case GeneratedKind::kAisle: return "aisle";
    case GeneratedKind::kLongAisle: return "long-aisle";
    case GeneratedKind::kFleet: return "fleet";
    case GeneratedKind::kMothership: return "mothership";
  }
  return "?";
}

std::optional<GeneratedKind> generatedKindFromName(const std::string& name) {
  for (auto kind : {GeneratedKind::kAisle, GeneratedKind::kLongAisle, GeneratedKind::kFleet, GeneratedKind::kMothership})
    if (name == toString(kind)) return kind;
  return std::nullopt;
}

std::string generateScenarioJson(GeneratedKind kind, std::uint64_t seed) {
  Draw d(seed);
  for (int attempt = 0; attempt < kMaxDraws; ++attempt) {
    Json j = kind == GeneratedKind::kAisle       ? aisleScenario(d, seed)
             : kind == GeneratedKind::kLongAisle ? longAisleScenario(d, seed)
             : kind == GeneratedKind::kFleet     ? fleetScenario(d, seed)
                                                 : mothershipScenario(d, seed);
    const auto loaded = parseScenario(j.dump(1), j["name"].get<std::string>());
    if (!loaded.ok()) throw std::logic_error("generated scenario does not load: " + loaded.message());
    if (!feasible(*loaded.scenario, kind)) continue;
    // Drawn after the layout, so that a layout does not depend on whether its robots have odometry.
    for (Json& vehicle : j["vehicles"])
      if (vehicle["kind"] == "ground" && d.chance(0.5)) vehicle["odometry"] = odometry(d, seed);
    const std::string text = j.dump(1);
    if (const auto with_odometry = parseScenario(text, j["name"].get<std::string>()); !with_odometry.ok())
      throw std::logic_error("generated scenario does not load: " + with_odometry.message());
    return text + "\n";
  }
  throw std::logic_error(std::string("no feasible ") + toString(kind) + " layout in " + std::to_string(kMaxDraws) +
                         " draws of seed " + std::to_string(seed));
}

Scenario generateScenario(GeneratedKind kind, std::uint64_t seed) {
  const std::string text = generateScenarioJson(kind, seed);
  auto loaded = parseScenario(text, std::string(toString(kind)) + "-" + std::to_string(seed));
  if (!loaded.ok()) throw std::logic_error(loaded.message());
  return *loaded.scenario;
}

}  // namespace daisy::scenario
