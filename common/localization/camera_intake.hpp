#pragma once
/// A camera's calibration as it arrives (daisy/camera/info, or a site file) and the one check every
/// service applies before using it, so that a camera is usable everywhere or nowhere: finite intrinsics
/// with positive focal lengths and image size, no skew and at most OpenCV's five distortion coefficients
/// (what the feature service can undistort), a finite mounting T_V_C whose quaternion is unit to within
/// kQuaternionTolerance (then normalized).

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "geometry/camera.hpp"
#include "runtime/decision.hpp"

namespace daisy::localization {

using geometry::Pose;

/// |‖q‖ - 1| above this makes a mounting invalid: the tolerance every received pose is held to
/// (transport::kQuaternionNormTolerance), so a calibration from a file passes where one from the wire would.
inline constexpr double kQuaternionTolerance = 1e-6;
/// Larger images are refused (a malformed size, not a camera).
inline constexpr std::uint32_t kMaxImageSidePx = 1u << 16;

/// A calibration before it is checked: the values as they came.
struct CameraCalibration {
  std::uint64_t camera_id = 0;
  std::uint64_t vehicle_id = 0;
  std::string name;
  std::uint32_t width_px = 0, height_px = 0;
  double fx_px = 0, fy_px = 0, cx_px = 0, cy_px = 0, skew_px = 0;
  /// OpenCV order.
  std::vector<double> distortion;
  /// T_V_C: position (m) and quaternion (w, x, y, z) as given, not normalized.
  Eigen::Vector3d position_V_C_m = Eigen::Vector3d::Zero();
  Eigen::Vector4d quaternion_V_C_wxyz = Eigen::Vector4d(1, 0, 0, 0);
};

/// The calibration of a camera model mounted at T_V_C.
CameraCalibration calibrationOf(std::uint64_t camera_id, std::uint64_t vehicle_id, const std::string& name,
                                const geometry::CameraModel& model, const Pose& T_V_C);

/// A checked camera of a vehicle's rig: what the estimators use.
struct RigCamera {
  std::uint64_t camera_id = 0;
  std::uint64_t vehicle_id = 0;
  std::string name;
  geometry::CameraModel model;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d K_inv = Eigen::Matrix3d::Identity();
  Pose T_V_C = Pose::Identity();
  /// Greenhouse case II (forward camera) or III (reverse): the optical axis' heading in V, else the
  /// mounting's x.
  bool forward = true;
};

/// Why a calibration is or is not usable.
enum class CameraDecision {
  kAccepted,
  kOtherVehicle,           ///< a camera of another vehicle than the one asked for (ignored)
  kOtherCamera,            ///< another camera than the one a per-camera service serves (ignored)
  kInvalidIntrinsics,      ///< non-finite values, focal lengths or image size not positive, absurd size
  kUnsupportedDistortion,  ///< skew, more than five non-zero coefficients, or non-finite ones
  kInvalidMounting,        ///< non-finite T_V_C or a quaternion that is not unit
};
const char* toString(CameraDecision decision);
runtime::Disposition dispositionOf(CameraDecision decision);

struct CameraIntake {
  CameraDecision decision = CameraDecision::kInvalidIntrinsics;
  std::optional<RigCamera> camera;  ///< set when accepted
};

/// Checks `calibration`; with `vehicle_id`, a camera of another vehicle is kOtherVehicle.
CameraIntake checkCamera(const CameraCalibration& calibration,
                         std::optional<std::uint64_t> vehicle_id = std::nullopt);

}  // namespace daisy::localization
