#include "runtime/detection_message.hpp"

#include "localization/site.hpp"
#include "runtime/localization_messages.hpp"

namespace daisy::runtime {

std::optional<localization::TargetView> targetViewOf(const vision::TargetDetection& d) {
  if (d.id < 0) return std::nullopt;
  localization::TargetView view;
  view.family = localization::familyName(d.family);
  view.code = static_cast<std::uint32_t>(d.id);
  view.target_id = localization::targetId(d.family, view.code);
  for (std::size_t i = 0; i < 4; ++i) {
    view.corners_px[i] = d.undistorted_corners_px[i];
    const Eigen::Matrix2d& C = d.undistorted_covariances_px2[i];
    // Symmetric to the last bit (the propagation J C J^T leaves rounding asymmetry).
    const double xy = 0.5 * (C(0, 1) + C(1, 0));
    view.covariances_px2[i] << C(0, 0), xy, xy, C(1, 1);
  }
  return view;
}

std::optional<msg::TargetObservation> observationOf(const vision::TargetDetection& d) {
  const std::optional<localization::TargetView> view = targetViewOf(d);
  if (!view) return std::nullopt;
  return toMessage(*view);
}

}  // namespace daisy::runtime
