#pragma once
/// The UAV paper's relations (seeds/001: Mehta, Kaiser, Gans, Dixon, "Homography-based coordinate
/// relationships for unmanned air vehicle regulation"): a moving camera I sees a drone's target π and
/// a stationary reference object π*; an a-priori image from the reference pose I_R shows π* and the
/// drone at its desired pose π_d. From the four images' points alone it yields the drone's rotation
/// and position error relative to its desired pose, expressed in I_R, so the errors do not depend on
/// where the camera is now.
///
/// Frames: F the drone's target, F_d its desired pose, F* the reference object. R*_r = R_IR_F* is
/// known (Remark 1). π and π* are parallel with normal n* (level drone), and the drone's i-th corner
/// corresponds to the reference object's i-th corner (s_1i = s_2i, same target shape).

#include <Eigen/Core>
#include <string>

#include "geometry/camera.hpp"
#include "geometry/homography.hpp"
#include "geometry/homography_decomposition.hpp"

namespace daisy::geometry::uav {

/// The points of one drone and of the reference object in the current and a-priori images (pixels).
struct UavImagePoints {
  Points2 uav_px;                ///< p_i: the drone's target in I
  Points2 reference_px;          ///< p*_i: the reference object in I
  Points2 desired_px;            ///< p_rd,i: the drone's target at its desired pose in I_R
  Points2 reference_apriori_px;  ///< p*_r,i: the reference object in I_R
};

enum class RegulationStatus {
  kOk,
  kBadHomography,      ///< one of G, G_rd, G_r could not be estimated (see `detail`)
  kBadDecomposition,   ///< one of H, H_rd, H_r could not be decomposed (see `detail`)
};

/// The regulation errors and every intermediate quantity of the paper.
struct RegulationError {
  RegulationStatus status = RegulationStatus::kBadHomography;
  std::string detail;
  Eigen::Matrix3d G, G_rd, G_r;                  ///< projective homographies, eqs. (32)-(33)
  HomographyDecomposition H, H_rd, H_r;          ///< Euclidean homographies, eqs. (22)-(24)
  Eigen::Matrix3d R_bar, R_bar_rd, R_r;          ///< eq. (11)
  Eigen::Matrix3d R_star, R, R_rd, R_prime;      ///< R* (F*→I), R (F→I), R_rd (F_d→I_R), R' (F→I_R)
  Eigen::Matrix3d H_bar_r;                       ///< eq. (25): maps m_1 to m'_1
  double alpha_1 = 0, alpha_r1 = 0, alpha_rd1 = 0;  ///< depth ratios of point 1, eqs. (22)-(24)
  double depth_ratio_1 = 0;                      ///< z'_1 / z_1, eq. (27)
  Eigen::Vector3d m_prime_1;                     ///< m'_1: the drone's point 1 in I_R, normalized
  Eigen::Vector3d m_e, m_erd;                    ///< extended coordinates, eqs. (40)-(41)
  Eigen::Vector3d e_v, e_w;                      ///< e_v = m_e - m_erd (39), e_ω = q_v - q_vrd (38)
  bool ok() const { return status == RegulationStatus::kOk; }
};

/// The first half of the relations: the projective homographies G, G_rd, G_r of eqs. (32)-(33) and their
/// Euclidean homographies H, H_rd, H_r (eqs. (22)-(24)), each decomposed with its plane's known normal
/// (n*_r from R*_r, n* from H_r), one solution each. What the homography service publishes per drone.
struct UavHomographies {
  RegulationStatus status = RegulationStatus::kBadHomography;
  std::string detail;
  Eigen::Matrix3d G, G_rd, G_r;
  HomographyDecomposition H, H_rd, H_r;
  bool ok() const { return status == RegulationStatus::kOk; }
};
UavHomographies uavHomographies(const UavImagePoints& points, const Eigen::Matrix3d& A, const Eigen::Matrix3d& R_star_r);

/// Which point sets of UavImagePoints changed (a bit mask for updateUavHomographies).
enum UavPointSet : unsigned {
  kUavPoints = 1,             ///< uav_px: changes G, hence H
  kReferencePoints = 2,       ///< reference_px: G and G_r, hence H_r and H
  kDesiredPoints = 4,         ///< desired_px: G_rd, hence H_rd
  kReferenceAprioriPoints = 8 ///< reference_apriori_px: G_rd and G_r, hence all three
};
/// `base` (from uavHomographies of the same A and R*_r) after the point sets in `changed` moved to `points`:
/// only what depends on them is estimated again, with the same result as uavHomographies(points, ...).
/// For numeric derivatives, where one set moves at a time.
UavHomographies updateUavHomographies(const UavHomographies& base, const UavImagePoints& points, const Eigen::Matrix3d& A,
                                      const Eigen::Matrix3d& R_star_r, unsigned changed);

/// The second half: R̄, R̄_rd, R_r, H̄_r, the depth ratio (27), e_ω and e_v from the homographies of
/// `uavHomographies` and point 1 of the drone in I and I_R and of the reference object in I. With `level`
/// as below. A status other than kOk in `homographies` is passed on.
RegulationError regulationErrorFromHomographies(const UavHomographies& homographies, const UavImagePoints& points,
                                                const Eigen::Matrix3d& A, const Eigen::Matrix3d& R_star_r,
                                                bool level = false);

/// Both halves: e_v, e_ω from the four images' points, intrinsics A and the known R*_r (F* → I_R). R*_r also gives
/// π*'s normal in I_R, which picks the physical solution of every decomposition. With `level`, the
/// paper's assumption that π and π* are parallel (n* shared) is imposed on the rotations as well: R̄ and
/// R̄_rd are taken as the nearest rotations about n* and n*_r, so a drone's measured tilt is exactly the
/// reference object's and image noise cannot tilt R' (e_v does not depend on R̄).
RegulationError regulationErrorFromImages(const UavImagePoints& points, const Eigen::Matrix3d& A,
                                          const Eigen::Matrix3d& R_star_r, bool level = false);

/// The rotation about unit axis n nearest to R (Frobenius norm): angle atan2(nᵀ w, tr R - nᵀ R n) with
/// w = vee(R - Rᵀ).
Eigen::Matrix3d nearestRotationAbout(const Eigen::Matrix3d& R, const Eigen::Vector3d& n);

/// e_v, e_ω from the true geometry: the drone T_IR_F, its desired pose T_IR_Fd and the reference
/// object T_IR_Fstar in I_R, and point 1 of the drone's (s_11) and the reference object's (s_21) corners.
struct TrueRegulationError {
  Eigen::Vector3d e_v, e_w;
  Eigen::Matrix3d R_prime, R_rd;
};
TrueRegulationError regulationErrorFromGeometry(const Pose& T_IR_F, const Pose& T_IR_Fd, const Pose& T_IR_Fstar,
                                                const Eigen::Vector3d& s_11, const Eigen::Vector3d& s_21);

/// e_ω of eq. (38): the vector parts of the unit quaternions (q0 >= 0) of R' and R_rd, subtracted.
Eigen::Vector3d rotationError(const Eigen::Matrix3d& R_prime, const Eigen::Matrix3d& R_rd);

}  // namespace daisy::geometry::uav
