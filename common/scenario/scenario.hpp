#pragma once
/// A scenario as plain structs: targets, vehicles with cameras and trajectories, renderer noise.
/// Frames (DESIGN.md): G world (z up), V vehicle body (x forward, y left, z up), C camera optical
/// frame (x right, y down, z forward), T target (xy the target plane, z out of the printed face).
/// Units SI; angles in radians here (the file gives degrees).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "geometry/camera.hpp"

namespace daisy::scenario {

using geometry::Pose;

enum class TargetFamily { kAprilTag36h11, kRectangle };

/// Colours of the greenhouse paper's rectangular targets; a rectangle's id comes from its colour.
enum class Colour { kRed, kGreen, kBlue, kYellow, kCyan, kMagenta, kOrange };

/// Name used in scenario files ("red", ...).
const char* colourName(Colour colour);
/// Parses a colour name; nullopt when unknown.
std::optional<Colour> colourFromName(const std::string& name);
/// The printed colour as 8-bit sRGB (R, G, B).
std::array<std::uint8_t, 3> colourRgb(Colour colour);

/// One planar target.
struct Target {
  std::string id;
  TargetFamily family = TargetFamily::kAprilTag36h11;
  /// AprilTag 36h11 code (0..586); -1 for rectangles.
  int code = -1;
  /// Rectangles only.
  Colour colour = Colour::kRed;
  /// Extent along the target's x and y. For an AprilTag both equal the file's size_m: the side of
  /// the black square (OpenCV's markerLength), without the white quiet zone.
  double width_m = 0;
  double height_m = 0;
  /// Target frame in G.
  Pose T_G_T = Pose::Identity();
  /// True when the pose is known to the services (surveyed); otherwise truth for the simulator only.
  bool surveyed = false;
  /// A target carried by a vehicle (a drone's target, the UAV paper's F): the vehicle's id and the
  /// target's pose in the vehicle frame. T_G_T is then where it is at t = 0.
  std::string mounted_on;
  Pose T_V_T = Pose::Identity();
  bool mounted() const { return !mounted_on.empty(); }
};

struct Camera {
  std::string id;
  double rate_hz = 0;
  geometry::CameraModel intrinsics;
  /// Camera optical frame in the vehicle frame.
  Pose T_V_C = Pose::Identity();
};

enum class VehicleKind { kGround, kAir };

/// A trajectory waypoint. Exactly one of yaw_rad and q_G_V is set; q_G_V only for air vehicles.
struct Waypoint {
  double t_s = 0;
  /// Origin of V in G (on the floor for a ground vehicle).
  Eigen::Vector3d position_G = Eigen::Vector3d::Zero();
  /// Heading about G's z, not wrapped: interpolation is linear in this value.
  std::optional<double> yaw_rad;
  /// Full orientation of V in G (air vehicles), interpolated by slerp.
  std::optional<Eigen::Quaterniond> q_G_V;
};

/// The noise of the wheel odometry the simulator publishes for a ground vehicle (idl/scenario.proto,
/// WheelOdometry): white noise on each tick's twist, σ_v = linear_sigma_mps + linear_sigma_fraction |v|
/// per axis, σ_ω = angular_sigma_radps + angular_sigma_fraction |ω| + angular_sigma_per_m |v|.
struct WheelOdometry {
  double linear_sigma_mps = 0.01;
  double linear_sigma_fraction = 0.05;
  double angular_sigma_radps = 0.005;
  double angular_sigma_fraction = 0.05;
  double angular_sigma_per_m = 0.02;
  std::uint64_t seed = 0;
};

struct Vehicle {
  std::string id;
  VehicleKind kind = VehicleKind::kGround;
  std::vector<Camera> cameras;
  /// At least one waypoint, times strictly increasing; all waypoints use yaw or all quaternions.
  std::vector<Waypoint> trajectory;
  /// Air vehicles: the desired T_G_V the regulation drives toward (UAV paper).
  std::optional<Pose> desired_pose;
  /// Air vehicles: moved by velocity commands (daisy/uav/command) from the first waypoint, which is then
  /// the only one, instead of following the trajectory.
  bool commanded = false;
  /// Commanded vehicles: roll and pitch drawn each tick with this sigma (radians): a drone that is not
  /// quite level, against the UAV paper's assumption.
  double tilt_noise_rad = 0;
  /// Ground vehicles: the simulator publishes wheel odometry with this noise.
  std::optional<WheelOdometry> odometry;
};

/// What a real camera does to the image beyond a Gaussian blur and Gaussian noise (the scenario's
/// `noise`, idl/scenario.proto; vision/camera_effects.hpp applies it).
struct CameraEffects {
  /// Exposure time (s): the renderer averages the scene over it as the camera moves (motion blur).
  double exposure_s = 0;
  /// Radius (px) of the pillbox kernel of an out-of-focus lens; 0 for none.
  double defocus_radius_px = 0;
  /// Fraction of the light lost in the image's corners, falling off with the square of the distance
  /// from the centre (a cos⁴ law's first term); 0..0.9.
  double vignetting = 0;
  /// Light that falls unevenly across the scene: a gain 1 ± this across the image, along a direction
  /// drawn from the scene's seed; 0..0.9.
  double illumination_gradient = 0;
  /// Shot noise: a pixel at grey level 255 collected this many electrons (Poisson, so its variance in
  /// grey levels is I·255/full_well); 0 for none.
  double full_well_electrons = 0;
  /// Read noise σ (grey levels), added to the shot noise.
  double read_noise = 0;
  /// JPEG compression at this quality (1..100); 0 for none.
  int jpeg_quality = 0;
  /// A colour sensor's Bayer filter (RGGB) and the camera's interpolation of the two colours each pixel
  /// did not see, before JPEG: it bends edges at the pixel scale (OpenCV's bilinear and edge-aware
  /// demosaicing; not its VNG, whose output OpenCV 4.6 shifts by two rows, opencv/opencv#5089).
  /// kNone: a monochrome sensor.
  enum class Demosaicing { kNone, kBilinear, kEdgeAware };
  Demosaicing demosaicing = Demosaicing::kNone;
};

/// "none", "bilinear", "edge_aware" (the scenario's noise.demosaicing).
std::optional<CameraEffects::Demosaicing> demosaicingFromName(const std::string& name);

/// What the renderer adds to every image (DESIGN.md): never injected into corner truth.
struct Noise {
  /// Gaussian per-pixel intensity noise, grey levels of 0..255.
  double intensity_sigma = 0;
  /// Gaussian blur sigma in pixels; 0 for none.
  double blur_sigma_px = 0;
  /// What a real camera adds (vision/camera_effects.hpp applies it).
  CameraEffects effects;
  std::uint64_t seed = 0;
};

struct Scenario {
  std::string name;
  std::vector<Target> targets;
  std::vector<Vehicle> vehicles;
  Noise noise;
  /// T_G_C of the camera that took the a-priori (reference) image (mothership scenario).
  std::optional<Pose> reference_camera_pose;
};

}  // namespace daisy::scenario
