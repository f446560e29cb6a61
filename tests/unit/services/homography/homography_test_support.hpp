#pragma once
/// Helpers of the homography tests: the core driven with the messages the node receives and publishes
/// (converted as the node converts them), and a published estimate read back as a camera pose.

#include <string>
#include <vector>

#include "homography/homography_core.hpp"
#include "runtime/localization_messages.hpp"

namespace daisy::services::homography::testing {

/// T_T_Ccur of candidate `candidate` of a published estimate: T_T_Cref T_Ccur_Cref⁻¹, T_Ccur_Cref = [R, d*
/// x_h].
inline Pose cameraInTarget(const msg::HomographyEstimate& estimate, std::size_t candidate) {
  return localization::canonicalReferenceCamera(estimate.reference_distance_m) *
         runtime::toStampedHomography(estimate).homography.cameraMotion(candidate).inverse();
}

/// K of a CameraInfo.
inline Eigen::Matrix3d intrinsicMatrix(const msg::CameraInfo& info) {
  return localization::checkCamera(runtime::toCalibration(info)).camera.value().K;  // as the services take it
}

/// What the node publishes for a frame, and the counters it adds.
struct Processed {
  std::vector<msg::HomographyEstimate> estimates;
  std::vector<std::string> counters;
};

inline Processed processFrame(HomographyCore& core, const msg::FrameFeatures& frame,
                              std::int64_t now_ns = 0) {
  const FrameResult result = core.processFrame(runtime::toFrameObservations(frame), now_ns);
  Processed out;
  for (const auto& e : result.estimates) out.estimates.push_back(runtime::toMessage(e));
  for (const auto& event : countedEvents(result)) out.counters.push_back(event.counter);
  return out;
}

inline std::vector<msg::HomographyEstimate> process(HomographyCore& core, const msg::FrameFeatures& frame) {
  return processFrame(core, frame).estimates;
}

inline localization::CameraDecision setCamera(HomographyCore& core, const msg::CameraInfo& info) {
  return core.setCamera(runtime::toCalibration(info));
}

inline MapRecordDecision setTarget(HomographyCore& core, const msg::TargetEstimate& estimate) {
  return core.setTarget(estimate.target_id, runtime::toExternalEstimate(estimate));
}

}  // namespace daisy::services::homography::testing
