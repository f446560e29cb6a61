#pragma once
/// The camera service's pure logic: which source to read (synthetic, folder, video, device), the
/// camera's description from the scenario, frame sources over OpenCV, synthetic rendering from the
/// simulator's truth, and the Image / CameraInfo messages. No DDS.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "geometry/camera.hpp"
#include "scenario/scenario.hpp"
#include "transport/messages.hpp"
#include "vision/renderer.hpp"

namespace daisy::camera {

enum class SourceKind { kSynthetic, kFolder, kVideo, kDevice };

/// A parsed --source: "synthetic", "folder:DIR", "video:FILE" or "device:N".
struct SourceSpec {
  SourceKind kind = SourceKind::kSynthetic;
  std::string path;  ///< folder or video file
  int device = -1;   ///< V4L2 device index (/dev/videoN)
};

/// The source, or what is wrong with the text (e.g. "--source: unknown kind 'foo' (synthetic,
/// folder:DIR, video:FILE, device:N)").
struct SourceParse {
  std::optional<SourceSpec> spec;
  std::string problem;
};
SourceParse parseSource(const std::string& text);

/// Image files of a folder (extensions png, jpg, jpeg, bmp, pgm, ppm, tif, tiff, any case) sorted by
/// file name; `problem` names the folder when it is missing, not a folder or holds no image.
struct FolderListing {
  std::vector<std::filesystem::path> files;
  std::string problem;
};
FolderListing listFolderImages(const std::string& folder);

/// Image encodings the camera publishes.
enum class Encoding { kMono8, kBgr8 };
const char* encodingName(Encoding encoding);

/// mono8, unless every target of the scenario is a coloured rectangle (their id is their colour).
Encoding defaultEncoding(const scenario::Scenario& scenario);

/// One camera of a scenario with its ids.
struct CameraSetup {
  std::string camera_name;
  std::string vehicle_name;
  std::uint64_t camera_id = 0;   ///< stableId(camera_name)
  std::uint64_t vehicle_id = 0;  ///< stableId(vehicle_name)
  geometry::CameraModel model;
  geometry::Pose T_V_C = geometry::Pose::Identity();
};

/// The camera named `camera_name` in the scenario, or nullopt.
std::optional<CameraSetup> findCamera(const scenario::Scenario& scenario, const std::string& camera_name);

/// CameraInfo of the camera (intrinsics, distortion, T_V_C, size), stamped `stamp_ns`.
msg::CameraInfo cameraInfoFrom(const CameraSetup& camera, std::int64_t stamp_ns);

/// An Image message of an 8-bit image in `encoding` (converted from grey or BGR as needed; step =
/// width * channels). Precondition: image is CV_8UC1 or CV_8UC3.
msg::Image toImageMessage(const cv::Mat& image, Encoding encoding, const CameraSetup& camera,
                          std::int64_t stamp_ns, std::uint64_t sequence_number);

/// The renderer's frame seed of one camera frame: a mix of the camera id and the stamp, so that a replay
/// of the same run renders the same noise.
std::uint64_t frameSeed(std::uint64_t camera_id, std::int64_t stamp_ns);

/// Renders a scenario camera from the simulator's truth of that camera (its T_G_E is T_G_C).
class SyntheticCamera {
 public:
  /// Throws std::invalid_argument (from the renderer) on targets it cannot draw.
  SyntheticCamera(const scenario::Scenario& scenario, CameraSetup camera, Encoding encoding);

  /// True when `truth` is this camera's entity (kind camera, entity_id = camera id).
  bool isOwnTruth(const msg::SimTruth& truth) const;
  /// The scenario index of the target `truth` is about when that target rides on a vehicle (its pose
  /// then comes from the simulator), else nullopt.
  std::optional<std::size_t> mountedTargetOf(const msg::SimTruth& truth) const;
  /// Draws mounted target `index` at T_G_T from now on.
  void moveTarget(std::size_t index, const msg::Pose& T_G_T);
  /// Renders the frame the truth describes (T_G_C = truth.T_G_E, noise seed from id and stamp).
  vision::RenderedFrame render(const msg::SimTruth& truth);

  const CameraSetup& camera() const { return camera_; }
  Encoding encoding() const { return encoding_; }

 private:
  CameraSetup camera_;
  Encoding encoding_;
  vision::Renderer renderer_;
  std::vector<std::pair<std::uint64_t, std::size_t>> mounted_;  ///< entity id, target index
};

/// Frames from a folder, a video file or a device, through OpenCV.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// The next frame (CV_8UC1 or CV_8UC3); nullopt when the source ended or failed (see problem()).
  virtual std::optional<cv::Mat> read() = 0;
  /// Why the last read() returned nullopt: empty when the source simply ended.
  virtual std::string problem() const = 0;
  /// "folder DIR (N images)", "video FILE", "device N".
  virtual std::string describe() const = 0;
  /// Frame rate the source suggests (video files), 0 if none.
  virtual double nativeFps() const { return 0.0; }
  /// Files skipped because they could not be decoded (folders).
  virtual std::uint64_t unreadable() const { return 0; }
};

/// Opens a folder, video or device source. Returns nullptr with `problem` naming it when the folder is
/// missing or empty, the video cannot be opened, or the device cannot be opened. For kSynthetic:
/// nullptr and a problem.
std::unique_ptr<FrameSource> openFrameSource(const SourceSpec& spec, Encoding encoding, std::string& problem);

}  // namespace daisy::camera
