#pragma once
/// Least-squares pose from reprojection error, with covariance from corner noise.
///
/// Two problems share one solver:
///  - body pose T_G_B: cameras rigidly on the body (T_B_C known), points known in G. This is daisy's
///    rig estimator: every corner of every target seen by every camera of a vehicle at one instant.
///  - target pose T_G_B: points known in the body (a target's corners s_i), cameras known in G. This
///    places a new target from cameras whose poses are known (daisy-chaining).
/// The pose is perturbed on the left in G: R <- exp([δθ]x) R, t <- t + δt, so a yaw step turns the
/// body about its own origin. Covariances are 6x6 over (δt, δθ) in G; rows and columns of degrees of
/// freedom a model holds fixed are zero.

#include <Eigen/Core>
#include <vector>

#include "geometry/camera.hpp"

namespace daisy::geometry {

/// Which degrees of freedom are estimated.
enum class PoseModel {
  kFull6Dof,    ///< x, y, z, roll, pitch, yaw (air vehicles, targets in general)
  kPlanar3Dof,  ///< x, y, yaw; z, roll and pitch held (a ground vehicle on the plane of motion)
  kLevel4Dof,   ///< x, y, z, yaw; roll and pitch held (a level target at unknown height)
};

enum class PoseStatus {
  kOk,
  kTooFewPoints,    ///< fewer observations than the model needs to be observable
  kNonFinite,       ///< an input is NaN or infinite
  kBehindCamera,    ///< a point is behind its camera at the solution
  kDegenerate,      ///< the normal equations are singular (e.g. all points on one ray)
  kNotConverged,    ///< the iteration limit was hit before convergence
};

const char* toString(PoseStatus status);

/// One corner seen by one camera. `pixel_px` is undistorted (ideal pinhole) pixel coordinates.
struct PoseObservation {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  /// Body problem: T_B_C. Target problem: T_G_C.
  Pose T_camera = Pose::Identity();
  /// Body problem: the point in G. Target problem: the point in the body frame.
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector2d pixel_px = Eigen::Vector2d::Zero();
  /// Pixel noise covariance of this corner (px²).
  Eigen::Matrix2d covariance_px = Eigen::Matrix2d::Identity();
};

struct PoseEstimationOptions {
  int max_iterations = 100;  // a four-point view of a small, frontal target converges only linearly
  /// Stop when the step's largest component falls below this (m or rad)...
  double step_tolerance = 1e-10;
  /// ...or when a step lowers the cost by less than this fraction of it.
  double relative_cost_tolerance = 1e-8;
};

struct PoseEstimate {
  PoseStatus status = PoseStatus::kTooFewPoints;
  Pose T_G_B = Pose::Identity();
  /// Covariance over (δt, δθ) in G (m², rad²).
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  /// Root-mean-square reprojection error (px).
  double rms_px = 0;
  int iterations = 0;
  bool ok() const { return status == PoseStatus::kOk; }
};

/// T_G_B of a body carrying the cameras, from points known in G, started at `T_G_B_initial`.
PoseEstimate estimateBodyPose(const std::vector<PoseObservation>& observations, const Pose& T_G_B_initial,
                              PoseModel model, const PoseEstimationOptions& options = {});

/// T_G_B of a body carrying the points (a target), seen by cameras known in G.
PoseEstimate estimateTargetPose(const std::vector<PoseObservation>& observations, const Pose& T_G_B_initial,
                                PoseModel model, const PoseEstimationOptions& options = {});

/// The planar part of a pose: yaw about z of R's heading and (x, y) of t; z, roll and pitch set to
/// `z`, 0, 0. Used to start a planar estimate from an unconstrained one.
Pose planarPose(const Pose& T, double z = 0.0);

}  // namespace daisy::geometry
