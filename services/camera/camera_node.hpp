#pragma once
/// The camera service's DDS side: CameraInfo (transient local) and Image (sensor-data QoS) of one camera,
/// from the simulator's truth (synthetic) or from a folder, video file or device.

#include <memory>
#include <string>

#include "camera/camera_core.hpp"
#include "runtime/service.hpp"

namespace daisy::camera {

struct CameraOptions {
  std::string camera;              ///< camera name in the scenario
  std::string source = "synthetic";
  double fps = 0.0;                ///< folder / video / device; 0: folder 10, video its own rate, device its own pace
  std::string on_end = "exit";     ///< exit | wait
  std::string encoding = "auto";   ///< mono8 | bgr8 | auto (bgr8 when the scenario has only rectangles)
};

/// Runs the camera until stopped (or its source ends with --on-end exit). Counters: published.frames,
/// dropped.behind (synthetic truths replaced before they were rendered), time_us.render_total,
/// dropped.size_mismatch / dropped.unreadable (file sources), dropped.write_failed.
/// `source` is nullptr for the synthetic source (rendered from the scenario's targets).
int runCamera(runtime::Service& service, const CameraOptions& options, const CameraSetup& camera, Encoding encoding,
              std::unique_ptr<FrameSource> source);

/// Checks the options against the scenario and opens the source: the camera's setup, encoding and
/// source, or one line naming the problem (the process then exits with code 2).
struct CameraPlan {
  std::optional<CameraSetup> camera;
  Encoding encoding = Encoding::kMono8;
  std::unique_ptr<FrameSource> source;
  std::string problem;
};
CameraPlan planCamera(const scenario::Scenario* scenario, const std::string& scenario_path, const CameraOptions& options);

}  // namespace daisy::camera
