#pragma once
/// The pose of one detected square tag in the camera frame, with both planar-pose solutions: a tag seen
/// nearly face-on, or small, fits two poses almost equally well (its tilt flips), and a single view
/// cannot say which is right. The caller learns which case it has (PlanePoseSolutions::ambiguous).

#include "geometry/camera.hpp"
#include "geometry/plane_pose.hpp"
#include "vision/detector.hpp"

namespace daisy::vision {

/// The corners' noise one pose estimate assumes: the root mean of the undistorted corners' variances
/// (half the trace of each covariance) [px].
double meanCornerSigmaPx(const TargetDetection& detection);

/// T_C_T of a square tag of side `tag_size_m` from its undistorted corners, both solutions and the
/// ambiguity verdict. `detection` must have its undistorted corners (every daisy detector fills them).
geometry::PlanePoseSolutions tagPose(const TargetDetection& detection, const geometry::CameraModel& camera,
                                     double tag_size_m, const geometry::PlanePoseAmbiguityRule& rule = {});

}  // namespace daisy::vision
