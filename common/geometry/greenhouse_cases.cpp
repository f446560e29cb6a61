#include "geometry/greenhouse_cases.hpp"

#include <Eigen/Dense>

namespace daisy::geometry::greenhouse {
namespace {

/// Normalized coordinates (x/z, y/z) of points in a camera frame.
Points2 normalizedCameraPoints(const Points3& points) {
  Points2 m;
  m.reserve(points.size());
  for (const auto& p : points) m.push_back(p.hnormalized());
  return m;
}

std::vector<PoseObservation> pixelObservations(const Points3& points, const Points2& pixels,
                                               const Eigen::Matrix3d& A, const Pose& T_camera, double sigma_px) {
  std::vector<PoseObservation> observations(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    observations[i].K = A;
    observations[i].T_camera = T_camera;
    observations[i].point = points[i];
    observations[i].pixel_px = pixels[i];
    observations[i].covariance_px = sigma_px * sigma_px * Eigen::Matrix2d::Identity();
  }
  return observations;
}

}  // namespace

Points3 reconstructReferencePoints(const Points2& p_ref_px, const Eigen::Matrix3d& A, double d_ref) {
  Points3 m;
  m.reserve(p_ref_px.size());
  for (const auto& n : normalizedPoints(p_ref_px, A)) m.push_back(d_ref * n.homogeneous());  // eq. (17)
  return m;
}

Pose referenceCameraFromTarget(const Points3& m_ref, const Points3& s, const Eigen::Matrix3d& R_ref_target) {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < m_ref.size(); ++i) x += m_ref[i] - R_ref_target * s[i];  // eq. (1)
  Pose T_ref_target = Pose::Identity();
  T_ref_target.linear() = R_ref_target;
  T_ref_target.translation() = x / static_cast<double>(m_ref.size());
  return T_ref_target;
}

CameraMotion cameraMotionFromReference(const Points2& p_ref_px, const Points2& p_cur_px, const Eigen::Matrix3d& A_ref,
                                       const Eigen::Matrix3d& A_cur, double d_ref,
                                       const DecompositionOptions& options) {
  CameraMotion motion;
  motion.homography = estimateHomography(p_ref_px, p_cur_px);  // eq. (27) / (36)
  if (!motion.homography.ok()) return motion;
  const Eigen::Matrix3d H = euclideanHomography(motion.homography.G, A_ref, A_cur);
  motion.decomposition =
      decomposeHomography(H, normalizedPoints(p_ref_px, A_ref), normalizedPoints(p_cur_px, A_cur), options);
  if (!motion.decomposition.ok()) return motion;
  const HomographySolution& s = motion.decomposition.best();
  motion.T_cur_ref.linear() = s.R;
  motion.T_cur_ref.translation() = d_ref * s.t;  // eq. (26)
  return motion;
}

PoseEstimate planarCameraMotionFromReference(const Points3& m_ref, const Points2& p_cur_px,
                                             const Eigen::Matrix3d& A_cur, double sigma_px,
                                             const Pose& T_ref_cur_initial) {
  // I_RF plays G: its z axis is the plane normal, so the planar model turns about it and moves in its
  // xy-plane at z = 0 (the camera keeps its height).
  const auto observations = pixelObservations(m_ref, p_cur_px, A_cur, Pose::Identity(), sigma_px);
  return estimateBodyPose(observations, planarPose(T_ref_cur_initial, 0.0),
                          PoseModel::kPlanar3Dof);
}

Points3 virtualCoordinates(const Points3& m_R, const Pose& T_F_R) {
  Points3 virtual_points;
  virtual_points.reserve(m_R.size());
  for (const auto& m : m_R) virtual_points.push_back(T_F_R * m);  // eq. (39)
  return virtual_points;
}

ChainedTarget chainTargetFromVirtualPoints(const Points3& m_virtual, const Points2& p_F_px,
                                           const Eigen::Matrix3d& A_F, const Pose& T_G_Fstar,
                                           const Pose& T_Fcam_Fstar) {
  ChainedTarget chained;
  Points2 virtual_px;
  virtual_px.reserve(m_virtual.size());
  for (const auto& m : m_virtual) virtual_px.push_back((A_F * m).hnormalized());
  chained.homography = estimateHomography(virtual_px, p_F_px);  // eq. (44)
  if (!chained.homography.ok()) return chained;
  // π*'s normal and distance in I_F follow from the virtual points (a plane through them).
  const Eigen::Vector3d n_virtual = T_Fcam_Fstar.linear().col(2);
  const double d_virtual = n_virtual.dot(m_virtual.front());
  DecompositionOptions options;
  options.normal_prior = d_virtual >= 0 ? n_virtual : Eigen::Vector3d(-n_virtual);
  const Eigen::Matrix3d H = euclideanHomography(chained.homography.G, A_F, A_F);
  chained.decomposition = decomposeHomography(H, normalizedCameraPoints(m_virtual), normalizedPoints(p_F_px, A_F), options);
  if (!chained.decomposition.ok()) return chained;
  const HomographySolution& s = chained.decomposition.best();
  chained.motion.linear() = s.R;                                           // R*, eq. (42)
  chained.motion.translation() = std::abs(d_virtual) * s.t;                // x*_f = d' x*_h, eq. (43)
  const Pose T_Fcam_F = chained.motion * T_Fcam_Fstar;                     // eq. (40)
  chained.T_G_F = T_G_Fstar * T_Fcam_Fstar.inverse() * T_Fcam_F;           // eqs. (45)-(46)
  return chained;
}

PoseEstimate planarChainTarget(const Points3& m_virtual, const Points2& p_F_px, const Eigen::Matrix3d& A_F,
                               const Pose& T_G_Fcam, const Pose& T_Fcam_Fstar, const Pose& T_G_F_initial,
                               double sigma_px) {
  Points3 shape;
  shape.reserve(m_virtual.size());
  const Pose T_Fstar_Fcam = T_Fcam_Fstar.inverse();
  for (const auto& m : m_virtual) shape.push_back(T_Fstar_Fcam * m);
  const auto observations = pixelObservations(shape, p_F_px, A_F, T_G_Fcam, sigma_px);
  return estimateTargetPose(observations, T_G_F_initial, PoseModel::kLevel4Dof);
}

}  // namespace daisy::geometry::greenhouse
