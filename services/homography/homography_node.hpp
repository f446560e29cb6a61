#pragma once
/// The homography service's DDS adapter: daisy/features (this vehicle's cameras), daisy/camera/info and
/// daisy/map/targets in; daisy/homography out (one HomographyEstimate per frame and site target seen).
/// Everything it rejects is counted in the service's Health and logged at most once a second per reason.

#include <chrono>
#include <map>
#include <mutex>
#include <set>
#include <string>

#include "homography/homography_core.hpp"
#include "runtime/decision.hpp"
#include "runtime/service.hpp"
#include "transport/participant.hpp"

namespace daisy::services::homography {

class HomographyNode {
 public:
  /// Creates the writer and the readers on `participant`; samples flow from then on. `service` and
  /// `participant` must outlive the node.
  HomographyNode(runtime::Service& service, transport::Participant& participant, HomographyCore core);
  HomographyNode(const HomographyNode&) = delete;
  HomographyNode& operator=(const HomographyNode&) = delete;

 private:
  void onFeatures(const msg::FrameFeatures& frame);
  void onCameraInfo(const msg::CameraInfo& info);
  void onTarget(const msg::TargetEstimate& estimate);
  /// Adds 1 to the event's counter; a drop is also logged, at most once a second per counter.
  void count(const runtime::CountedEvent& event, const std::string& detail);

  runtime::Service& service_;
  std::mutex mutex_;  ///< the core and the writer: callbacks come from several DDS threads
  HomographyCore core_;
  std::map<std::string, std::chrono::steady_clock::time_point> last_log_;
  std::set<std::uint64_t> first_frame_logged_;  ///< cameras whose first homographies were logged
  transport::Writer<msg::HomographyEstimate> writer_;
  // Readers last: destroyed first, so no callback runs into a half-destroyed node.
  transport::Reader<msg::CameraInfo> camera_info_reader_;
  transport::Reader<msg::TargetEstimate> target_reader_;
  transport::Reader<msg::FrameFeatures> features_reader_;
};

}  // namespace daisy::services::homography
