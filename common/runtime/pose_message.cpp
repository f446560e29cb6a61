#include "runtime/pose_message.hpp"

#include <Eigen/Geometry>

namespace daisy::runtime {

msg::Pose toMessage(const geometry::Pose& T) {
  msg::Pose out;
  Eigen::Quaterniond q(T.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  out.position_m = {T.translation().x(), T.translation().y(), T.translation().z()};
  out.quaternion_wxyz = {q.w(), q.x(), q.y(), q.z()};
  return out;
}

geometry::Pose toPose(const msg::Pose& pose) {
  geometry::Pose T = geometry::Pose::Identity();
  const auto& q = pose.quaternion_wxyz;
  T.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(pose.position_m[0], pose.position_m[1], pose.position_m[2]);
  return T;
}

}  // namespace daisy::runtime
