#pragma once
/// The greenhouse paper's localization cases I-IV (seeds/000: Mehta et al., "Vision-based localization
/// of a wheeled mobile robot for greenhouse applications: a daisy-chaining approach", section 3),
/// written frame-correctly: every pose is a transform T_a_b (p_a = T_a_b p_b), so the paper's special
/// cases (R*_G = I, camera xy-plane parallel to the plane of motion) are inputs, not assumptions.
///
/// Names: F* the calibrated (surveyed) target, F a new target; I_RF the forward camera at the
/// reference location, I_F / I_R the forward / reverse camera now; m̄ Euclidean and m normalized
/// coordinates; s_i a target's corners in its own frame; d* the distance of π* from I_RF.

#include <Eigen/Core>

#include "geometry/camera.hpp"
#include "geometry/homography.hpp"
#include "geometry/homography_decomposition.hpp"
#include "geometry/pose_estimation.hpp"

namespace daisy::geometry::greenhouse {

/// Case I, eqs. (15) and (17): the reference image's points in I_RF, m̄*_RF,i = d* A⁻¹ p*_RF,i, for a
/// camera whose optical axis is normal to π* at distance d* = z*_G - z_c.
Points3 reconstructReferencePoints(const Points2& p_ref_px, const Eigen::Matrix3d& A, double d_ref);

/// Case I, eq. (1) with Remark 1: T_RF_F* from the reconstructed points and the known rotation R*_RF,
/// x*_fRF = mean_i(m̄*_RF,i - R*_RF s_i) (the paper uses i = 1 alone; the mean uses every corner).
Pose referenceCameraFromTarget(const Points3& m_ref, const Points3& s, const Eigen::Matrix3d& R_ref_target);

/// Eqs. (18)-(19), (28)-(29), (37)-(38), frame-correct: T_G_V = T_G_C T_V_C⁻¹.
inline Pose vehicleFromCamera(const Pose& T_G_C, const Pose& T_V_C) { return T_G_C * T_V_C.inverse(); }

/// Cases II and III: the motion of a camera from the reference view I_RF to a current view.
struct CameraMotion {
  HomographyResult homography;            ///< G_cur_RF from pixels, eq. (27) / (36)
  HomographyDecomposition decomposition;  ///< H = A_cur⁻¹ G A_ref: R, x_h, n*, α_i, eq. (25) / (34)
  Pose T_cur_ref = Pose::Identity();      ///< m̄_cur = T_cur_ref m̄_RF: (R_FRF, x_fFRF), eqs. (20), (26)
  bool ok() const { return homography.ok() && decomposition.ok(); }
};

/// Cases II (forward camera, A_cur = A_F) and III (reverse camera, A_cur = A_R; G_RRF = A_R H A_F⁻¹,
/// eq. (36)): the homography between the reference pixels and the current pixels of π*, decomposed
/// with the normal prior `options.normal_prior` (π*'s normal in I_RF); x_f = d* x_h, eq. (26) / (35).
CameraMotion cameraMotionFromReference(const Points2& p_ref_px, const Points2& p_cur_px, const Eigen::Matrix3d& A_ref,
                                       const Eigen::Matrix3d& A_cur, double d_ref,
                                       const DecompositionOptions& options = {});

/// The same motion under the paper's planar assumption (the cameras' xy-planes parallel to the plane of
/// motion and to π*): 3 DOF (x, y about the optical axis, yaw), least squares on the current pixels of
/// the reconstructed reference points m̄*_RF. Returns T_ref_cur (the current camera in I_RF).
PoseEstimate planarCameraMotionFromReference(const Points3& m_ref, const Points2& p_cur_px,
                                             const Eigen::Matrix3d& A_cur, double sigma_px,
                                             const Pose& T_ref_cur_initial = Pose::Identity());

/// Eq. (39): the virtual coordinates of π*'s points in I_F, m̄*'_i = T_F_R m̄*_R,i, from their
/// coordinates in the reverse camera and the rig's extrinsic T_F_R (the paper's R_RF, x_fRF).
Points3 virtualCoordinates(const Points3& m_R, const Pose& T_F_R);

/// Case IV: a new target F placed from the virtual points of π* in I_F and F's pixels in I_F.
struct ChainedTarget {
  HomographyResult homography;            ///< G* between the virtual pixels A_F m*'_i and p_F,i, eq. (44)
  HomographyDecomposition decomposition;  ///< H* = R* + x*_h n*'ᵀ, eq. (42)
  Pose motion = Pose::Identity();         ///< (R*, x*_f) in I_F: m̄_F,i = R* m̄*'_i + x*_f, eq. (40)
  Pose T_G_F = Pose::Identity();          ///< the new target in G, eqs. (45)-(46) frame-correct
  bool ok() const { return homography.ok() && decomposition.ok(); }
};

/// Eqs. (40)-(46): G* from the virtual pixels to p_F, decomposition with the prior n*' (π*'s normal in
/// I_F, from the virtual points), x*_f = d' x*_h with d' = n*'ᵀ m̄*'; then T_Fcam_F = motion T_Fcam_F*
/// and T_G_F = T_G_F* T_Fcam_F*⁻¹ T_Fcam_F. Requires F's corners to correspond to F*'s (same s_i).
ChainedTarget chainTargetFromVirtualPoints(const Points3& m_virtual, const Points2& p_F_px,
                                           const Eigen::Matrix3d& A_F, const Pose& T_G_Fstar,
                                           const Pose& T_Fcam_Fstar);

/// Case IV under the level-target assumption: T_G_F with 4 DOF (x, y, z, yaw; roll and pitch of
/// T_G_F_initial kept), least squares on F's pixels in the forward camera (pose T_G_Fcam) of F*'s
/// shape as reconstructed (the virtual points in F*'s frame), which F shares by assumption.
PoseEstimate planarChainTarget(const Points3& m_virtual, const Points2& p_F_px, const Eigen::Matrix3d& A_F,
                               const Pose& T_G_Fcam, const Pose& T_Fcam_Fstar, const Pose& T_G_F_initial,
                               double sigma_px);

}  // namespace daisy::geometry::greenhouse
