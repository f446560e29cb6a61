#pragma once
/// Reading a camera's calibration from a ROS camera_info file (what camera_calibration and
/// camera_info_manager write: image_width, image_height, camera_matrix, distortion_model,
/// distortion_coefficients), YAML or JSON.

#include <optional>
#include <string>

#include "geometry/camera.hpp"

namespace daisy::scenario {

/// The camera of a camera_info file, or why there is none.
struct CameraInfoLoadResult {
  std::optional<geometry::CameraModel> camera;
  std::string file;
  /// The key at fault ("camera_matrix.data"); empty when the problem is the file as a whole.
  std::string field;
  std::string problem;
  bool ok() const { return camera.has_value(); }
  /// "<file>: <field>: <problem>" (or "<file>: <problem>"); empty when ok.
  std::string message() const;
};

/// Reads `path`. camera_matrix.data is the row-major 3x3 K (zero skew, [2][2] = 1); the distortion
/// model must be plumb_bob or rational_polynomial with its last three coefficients zero (daisy's camera
/// has OpenCV's five: k1, k2, p1, p2, k3), or the coefficients absent. Never throws.
CameraInfoLoadResult loadCameraInfo(const std::string& path);

/// As loadCameraInfo, from the file's text; `source_name` stands for the file in messages.
CameraInfoLoadResult parseCameraInfo(const std::string& text, const std::string& source_name);

}  // namespace daisy::scenario
