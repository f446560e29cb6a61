#pragma once
/// `daisy detect IMAGE|DIR...`: the AprilTag detector on image files, as the feature service runs it
/// (its defaults). Per image every tag found, its corners and their covariances; with a tag size and the
/// camera's intrinsics, each tag's pose in the camera frame with its covariance, and whether the pose
/// is ambiguous (both planar-pose solutions and how well each fits). Text, or one JSON document.

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace daisy::tools {

/// Options of `daisy detect`.
struct DetectOptions {
  std::vector<std::string> inputs;  ///< image files and directories (their images, not recursive)
  /// The intrinsics, from one of: a camera_info file; a scenario and one of its cameras; fx, fy, cx, cy.
  std::string camera_info_path;
  std::string scenario_path;
  std::string camera_id;
  std::optional<double> fx, fy, cx, cy;
  std::vector<double> distortion;     ///< k1, k2, p1, p2, k3 (with fx ...); empty: none
  std::optional<double> tag_size_m;   ///< the black square's side; poses need it
  bool json = false;
  std::string draw_dir;               ///< write <image name>.png with outlines, ids and axes here
};

/// Runs `daisy detect`. Returns 0 when every image was read; 1 when any could not be (each named on
/// `err`, the others still reported); 2 for options that cannot work (no intrinsics with a tag size,
/// a camera id the scenario lacks, an input that does not exist), before any image is read.
int runDetect(const DetectOptions& options, std::ostream& out, std::ostream& err);

}  // namespace daisy::tools
