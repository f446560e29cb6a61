#pragma once
/// The pose graph of one vehicle's chain (loop closure): vehicle keyframes and targets, tied by every
/// keyframe's corners of every target it saw, optimised jointly with Ceres (a bundle adjustment over the
/// targets' corners). Daisy chaining fuses each target from vehicle poses that rest on its parents' estimates
/// of the moment, so a parent's later correction never reaches its descendants and the chain's error
/// grows with its length; the graph instead finds every keyframe and every target at once from all the
/// corners, so that a target seen again after a long chain (or another robot's independent estimate of it)
/// pulls the whole chain back.
///
/// - Keyframes: T_G_V, planar (x, y, yaw about G's z, from the keyframe's own z, roll and pitch) for ground
///   vehicles, 6-DOF for air ones.
/// - Targets: T_G_T, 6-DOF, left perturbation in G (mapping/map_record.hpp); fixed ones (surveyed) are
///   constants.
/// - Corner factors: the corner s_i of the target, through T_G_V T_V_C, projected by the camera's K (the
///   corners are undistorted pixels), against the measured pixel, whitened by the corner's covariance. A
///   Cauchy loss per sighting (its 8 whitened residuals together) keeps one bad detection from bending the
///   chain (pose_graph_test: a quad 18 px off moved the far targets 22 mm unweighted, 3.6 mm under a Huber
///   loss, under 2 mm under Cauchy's).
/// - Prior factors: a target pose with covariance from outside the graph (another robot's estimate).
/// - Covariance: the targets' marginal covariance at the optimum (ceres::Covariance, in the left
///   perturbation), times the sightings' mean whitened χ² per residual when that exceeds 1 (the corner
///   covariances are then too small for what the image did), times the target's number of sightings
///   (GraphOptions::correlated_sightings). Treated as independent, the sightings gave the chained targets
///   of a generated long aisle a mean NEES of 46 over six axes (loop_closure_replay_test, seed 1).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mapping/map_record.hpp"

namespace daisy::mapping {

/// A camera of the vehicle as the graph needs it: ideal pinhole K (corners undistorted) and T_V_C.
struct GraphCamera {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Pose T_V_C = Pose::Identity();
};

/// One target's four corners in one camera of one keyframe.
struct GraphSighting {
  std::uint64_t target_id = 0;
  GraphCamera camera;
  std::array<Eigen::Vector3d, 4> corners_T{};  ///< s_i in the target frame
  std::array<Eigen::Vector2d, 4> pixels_px{};
  std::array<Eigen::Matrix2d, 4> covariances_px2{};  ///< symmetric positive definite
};

struct Keyframe {
  std::int64_t stamp_ns = 0;
  /// The vehicle pose: the estimate when the keyframe was taken, the optimum after optimise().
  Pose T_G_V = Pose::Identity();
  std::vector<GraphSighting> sightings;
};

/// A target of the graph: its start (or fixed) pose and an optional prior from outside.
struct GraphTarget {
  Pose T_G_T = Pose::Identity();
  bool fixed = false;
  struct Prior {
    Pose T_G_T = Pose::Identity();
    Matrix6 covariance = Matrix6::Identity();
  };
  std::optional<Prior> prior;
};

struct GraphOptions {
  /// Keyframes are planar (x, y, yaw) rather than 6-DOF.
  bool planar = true;
  int max_iterations = 50;
  /// A target's sightings share their corner errors (the detector's bias for that target's views, which
  /// repeats from keyframe to keyframe), so they do not average down: its marginal covariance is scaled
  /// by its number of sightings, as the target map counts an observation's pixel part as common.
  bool correlated_sightings = true;
  /// Scale of the Cauchy loss on a sighting's whitened residual norm (√ of its χ² over 8 residuals).
  double robust_scale = 4.0;
};

struct OptimisedTarget {
  Pose T_G_T = Pose::Identity();
  Matrix6 covariance = Matrix6::Zero();
  int sightings = 0;
};

struct GraphResult {
  bool ok = false;
  std::string message;  ///< Ceres' summary line, or why it did not run
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;
  /// Mean whitened χ² per residual over the sightings at the optimum (the covariance's scale when > 1).
  double chi2_per_residual = 0;
  std::size_t keyframes = 0, sightings = 0;
  double seconds = 0;
  /// Every target of the graph that is not fixed and has at least one sighting or a prior.
  std::map<std::uint64_t, OptimisedTarget> targets;
};

class PoseGraph {
 public:
  explicit PoseGraph(GraphOptions options = {}) : options_(options) {}

  void addKeyframe(Keyframe keyframe) { keyframes_.push_back(std::move(keyframe)); }
  const std::vector<Keyframe>& keyframes() const { return keyframes_; }
  const GraphOptions& options() const { return options_; }

  /// Optimises the keyframes and the targets of `targets` that are not fixed, from their current values;
  /// sightings of targets not in `targets` are left out. The keyframes keep their optimised poses.
  /// Not ok (and nothing changed) when no target is fixed and none has a prior, or Ceres fails.
  GraphResult optimise(const std::map<std::uint64_t, GraphTarget>& targets);

 private:
  GraphOptions options_;
  std::vector<Keyframe> keyframes_;
};

}  // namespace daisy::mapping
