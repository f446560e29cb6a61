#pragma once
/// The experiment of the greenhouse paper, section 4, from its own numbers: intrinsics (47), rig (48),
/// surveyed target (49), pixels (50), (56), (62), (68)-(69), the paper's estimates (52)-(53), (58)-(59),
/// (64)-(65), (72)-(73) and measured truth (54)-(55), (60)-(61), (66)-(67), (74)-(75). Lengths are
/// converted from the paper's millimetres to metres here, at the boundary.
///
/// Two pipelines run on the same pixels: "decomposition" (the paper's homographies, decomposed without
/// constraint, frame-correct) and "planar" (the paper's own assumption: cameras parallel to the plane
/// of motion, level targets, solved as 3-DOF vehicle / 4-DOF target least squares).

#include <Eigen/Core>
#include <string>
#include <vector>

namespace daisy::paper {

/// One case's positions (m) and rotations.
struct CaseResult {
  std::string name;
  std::string compared;  ///< what the position is of (the vehicle, the reverse camera, the new target)
  Eigen::Vector3d paper, decomposition, planar, truth;
  Eigen::Matrix3d R_paper, R_decomposition, R_planar;  ///< truth is the identity in every case
  double paper_error_m() const { return (paper - truth).norm(); }
  double decomposition_error_m() const { return (decomposition - truth).norm(); }
  double planar_error_m() const { return (planar - truth).norm(); }
  double decomposition_rotation_error_deg() const;
  double planar_rotation_error_deg() const;
  bool ok = false;
  std::string failure;  ///< why a pipeline failed, when !ok
};

struct ExperimentResult {
  std::vector<CaseResult> cases;  ///< I, II, III, IV
  /// Position of the forward camera (the vehicle's origin) in case III, which the paper does not report.
  Eigen::Vector3d case_iii_vehicle_planar = Eigen::Vector3d::Zero();
};

/// Runs cases I-IV on the paper's data.
ExperimentResult runGreenhouseExperiment();

/// The table a person reads: per case the paper's estimate, ours with and without the planar
/// constraint, the measured truth and the errors (mm, degrees).
std::string formatExperiment(const ExperimentResult& result);

}  // namespace daisy::paper
