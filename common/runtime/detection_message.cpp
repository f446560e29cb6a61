#include "runtime/detection_message.hpp"

#include "localization/site.hpp"

namespace daisy::runtime {

std::optional<msg::TargetObservation> observationOf(const vision::TargetDetection& d) {
  if (d.id < 0) return std::nullopt;
  msg::TargetObservation obs;
  obs.family = localization::familyName(d.family);
  obs.code = static_cast<std::uint32_t>(d.id);
  obs.target_id = localization::targetId(d.family, obs.code);
  for (int i = 0; i < 4; ++i) {
    obs.corners_px[2 * i] = d.undistorted_corners_px[i].x();
    obs.corners_px[2 * i + 1] = d.undistorted_corners_px[i].y();
    const Eigen::Matrix2d& C = d.undistorted_covariances_px2[i];
    obs.corner_covariance_px2[4 * i + 0] = C(0, 0);
    // Symmetric to the last bit (the propagation J C J^T leaves rounding asymmetry).
    const double xy = 0.5 * (C(0, 1) + C(1, 0));
    obs.corner_covariance_px2[4 * i + 1] = xy;
    obs.corner_covariance_px2[4 * i + 2] = xy;
    obs.corner_covariance_px2[4 * i + 3] = C(1, 1);
  }
  return obs;
}

}  // namespace daisy::runtime
