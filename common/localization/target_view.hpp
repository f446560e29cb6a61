#pragma once
/// What a camera saw of the targets at one instant, as the localization code takes it: per target its
/// four corners undistorted (the pixels an ideal pinhole camera with the camera's K would see), in the
/// target frame's corner order (DESIGN.md), each with its 2x2 covariance. Converted once from
/// daisy/features at a service's node (runtime/localization_messages.hpp).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "geometry/homography.hpp"

namespace daisy::localization {

/// One target seen by one camera.
struct TargetView {
  std::uint64_t target_id = 0;  ///< runtime::targetKey(family, code)
  std::string family;           ///< the detector's tag family, e.g. "apriltag36h11"
  std::uint32_t code = 0;       ///< the tag's code within its family
  std::array<Eigen::Vector2d, 4> corners_px{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(),
                                            Eigen::Vector2d::Zero()};
  /// Covariance of each corner (px²), symmetric positive definite when it came through intake.
  std::array<Eigen::Matrix2d, 4> covariances_px2{Eigen::Matrix2d::Zero(), Eigen::Matrix2d::Zero(),
                                                 Eigen::Matrix2d::Zero(), Eigen::Matrix2d::Zero()};
};

/// Every target one camera saw in one frame.
struct FrameObservations {
  std::uint64_t camera_id = 0;
  std::uint64_t vehicle_id = 0;
  std::int64_t stamp_ns = 0;
  std::uint64_t sequence_number = 0;
  std::vector<TargetView> targets;
};

/// The four corners of a view (px), in order.
inline geometry::Points2 pixelsOf(const TargetView& view) {
  return {view.corners_px.begin(), view.corners_px.end()};
}

/// True when every corner and covariance entry is finite.
bool isFinite(const TargetView& view);

/// The mean corner standard deviation of a view (px): sqrt(mean of the covariances' diagonals), at least
/// 1e-3 px.
double meanCornerSigma(const TargetView& view);

/// A corner covariance fit to weigh a least-squares residual with: `covariance` when it is symmetric
/// positive definite, else the identity (1 px²), so a sensor's broken covariance cannot break the weights.
Eigen::Matrix2d usableCornerCovariance(const Eigen::Matrix2d& covariance);

}  // namespace daisy::localization
