#pragma once
/// The reference view of a calibrated target: the greenhouse paper's I_RF, the image a camera takes of
/// the target from a known pose, against which every later view of it is a homography (case I,
/// seeds/000 section 3, eqs. (1), (15)-(19)).
///
/// daisy needs no reference photograph: knowing the target's corners s_i, it places a virtual camera
/// Cref on the target's printed side, optical axis along -z_T, at distance d* (canonicalReferenceView),
/// and projects the corners with the current camera's K. The paper's experiment took a real photograph
/// at the reference location (measuredReferenceView). Either way the view is the points m̄*_i of π* in
/// Cref, their pixels p*_i, and the pose T_T_Cref; cases II-IV then run the same code.

#include <Eigen/Core>
#include <array>

#include "geometry/camera.hpp"
#include "geometry/homography.hpp"

namespace daisy::localization {

using geometry::Pose;

struct ReferenceView {
  geometry::Points3 m_ref;     ///< m̄*_i: the target's corners in Cref (m)
  geometry::Points2 p_ref_px;  ///< p*_i = K project(m̄*_i)
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  double distance_m = 0;  ///< d*: Cref to the target plane
  Pose T_T_Cref = Pose::Identity();
};

/// T_T_Cref = [Rx(π), (0, 0, d*)]: the canonical reference camera of a target (DESIGN.md conventions).
Pose canonicalReferenceCamera(double reference_distance_m);

/// The canonical view of corners `corners_T` by a camera with intrinsics K at distance d*:
/// m̄*_i = T_Cref_T s_i, p*_i = K project(m̄*_i).
ReferenceView canonicalReferenceView(const std::array<Eigen::Vector3d, 4>& corners_T,
                                     const Eigen::Matrix3d& K, double reference_distance_m);

/// Case I from a photograph: m̄*_i = d* A⁻¹ p*_i (eq. (17)), T_Cref_T from eq. (1) with the known rotation
/// R*_RF (Remark 1: x*_f as the mean over every corner).
ReferenceView measuredReferenceView(const geometry::Points2& p_ref_px, const Eigen::Matrix3d& A, double d_ref,
                                    const geometry::Points3& corners_T, const Eigen::Matrix3d& R_ref_target);

/// T_Ccur_Cref = [R, d* x_h] of a decomposition solution {R, x_h = t / d*} (greenhouse eq. (26)).
Pose referenceMotion(const Eigen::Matrix3d& R, const Eigen::Vector3d& x_h, double reference_distance_m);

/// T_G_V from the motion T_Ccur_Cref of the current camera against the reference view of a target at
/// T_G_T: T_G_C = T_G_T T_T_Cref T_Ccur_Cref⁻¹, T_G_V = T_G_C T_V_C⁻¹ (greenhouse eqs. (28)-(29) for the
/// forward camera, (37)-(38) for the reverse one, frame-correct).
Pose vehicleFromReferenceMotion(const Pose& T_G_T, const Pose& T_T_Cref, const Pose& T_Ccur_Cref,
                                const Pose& T_V_C);

}  // namespace daisy::localization
