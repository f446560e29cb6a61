#pragma once
/// What the mothership's fusion service computes per drone and image (the UAV paper, seeds/001, eqs.
/// (36)-(41)): the drone's regulation errors against its desired pose, expressed in the a-priori view I_R,
/// with their covariance. runtime/localization_messages converts it to daisy/uav/error.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "localization/pose_jacobians.hpp"
#include "localization/uav_homography.hpp"

namespace daisy::localization {

struct UavErrorEstimate {
  std::uint64_t uav_id = 0;
  std::int64_t stamp_ns = 0;  ///< of the image the errors come from
  UavTrack status = UavTrack::kTracked;
  std::string detail;  ///< why it is not tracked
  Eigen::Vector3d e_v = Eigen::Vector3d::Zero();
  Eigen::Vector3d e_omega = Eigen::Vector3d::Zero();
  Matrix6 covariance = Matrix6::Zero();  ///< of (e_v, e_ω); zero when not computed
  Eigen::Matrix3d R_prime = Eigen::Matrix3d::Zero();  ///< F to I_R (daisy's target frame)
  Eigen::Matrix3d R_rd = Eigen::Matrix3d::Zero();     ///< F at its desired pose to I_R
  Eigen::Vector3d m_e = Eigen::Vector3d::Zero();      ///< extended coordinates of point 1 in I_R, eq. (40)
  double reference_depth_m = 0;                       ///< z*_r1
  std::vector<double> depth_ratios;                   ///< α_1, α_r1, α_rd1, z'_1/z_1 when tracked
};

}  // namespace daisy::localization
