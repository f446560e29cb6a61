#include "localization/reference_view.hpp"

#include <Eigen/Geometry>

#include "geometry/greenhouse_cases.hpp"

namespace daisy::localization {

Pose canonicalReferenceCamera(double reference_distance_m) {
  Pose T_T_Cref = Pose::Identity();
  T_T_Cref.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();  // Rx(π)
  T_T_Cref.translation() = Eigen::Vector3d(0, 0, reference_distance_m);
  return T_T_Cref;
}

ReferenceView canonicalReferenceView(const std::array<Eigen::Vector3d, 4>& corners_T,
                                     const Eigen::Matrix3d& K, double reference_distance_m) {
  ReferenceView view;
  view.K = K;
  view.distance_m = reference_distance_m;
  view.T_T_Cref = canonicalReferenceCamera(reference_distance_m);
  const Pose T_Cref_T = view.T_T_Cref.inverse();
  for (const auto& s : corners_T) {
    view.m_ref.push_back(T_Cref_T * s);
    view.p_ref_px.push_back((K * view.m_ref.back()).hnormalized());
  }
  return view;
}

ReferenceView measuredReferenceView(const geometry::Points2& p_ref_px, const Eigen::Matrix3d& A, double d_ref,
                                    const geometry::Points3& corners_T, const Eigen::Matrix3d& R_ref_target) {
  ReferenceView view;
  view.K = A;
  view.distance_m = d_ref;
  view.p_ref_px = p_ref_px;
  view.m_ref = geometry::greenhouse::reconstructReferencePoints(p_ref_px, A, d_ref);  // eq. (17)
  view.T_T_Cref =
      geometry::greenhouse::referenceCameraFromTarget(view.m_ref, corners_T, R_ref_target).inverse();
  return view;
}

Pose referenceMotion(const Eigen::Matrix3d& R, const Eigen::Vector3d& x_h, double reference_distance_m) {
  Pose T_Ccur_Cref = Pose::Identity();
  T_Ccur_Cref.linear() = R;
  T_Ccur_Cref.translation() = reference_distance_m * x_h;
  return T_Ccur_Cref;
}

Pose vehicleFromReferenceMotion(const Pose& T_G_T, const Pose& T_T_Cref, const Pose& T_Ccur_Cref,
                                const Pose& T_V_C) {
  return geometry::greenhouse::vehicleFromCamera(T_G_T * T_T_Cref * T_Ccur_Cref.inverse(), T_V_C);
}

}  // namespace daisy::localization
