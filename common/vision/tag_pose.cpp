#include "vision/tag_pose.hpp"

#include <cmath>

#include "geometry/target_corners.hpp"

namespace daisy::vision {

double meanCornerSigmaPx(const TargetDetection& detection) {
  double sum = 0;
  for (const Eigen::Matrix2d& c : detection.undistorted_covariances_px2) sum += c.trace() / 2;
  return std::sqrt(sum / static_cast<double>(detection.undistorted_covariances_px2.size()));
}

geometry::PlanePoseSolutions tagPose(const TargetDetection& detection, const geometry::CameraModel& camera,
                                     double tag_size_m, const geometry::PlanePoseAmbiguityRule& rule) {
  geometry::Points2 pixels;
  for (const Eigen::Vector2d& p : detection.undistorted_corners_px) pixels.push_back(p);
  const double sigma = meanCornerSigmaPx(detection);
  return geometry::solvePlanePose(geometry::planeCorners(tag_size_m, tag_size_m), pixels, camera.K(),
                                  sigma > 0 ? sigma : 1.0, rule);
}

}  // namespace daisy::vision
