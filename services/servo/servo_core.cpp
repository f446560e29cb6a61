#include "servo/servo_core.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace daisy::services::servo {
namespace {

Eigen::Matrix3d matrixOf(const std::array<double, 9>& m) {
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = m[static_cast<std::size_t>(3 * r + c)];
  return R;
}

/// Scales v to at most `limit`; true when it had to.
bool saturate(Eigen::Vector3d& v, double limit) {
  const double n = v.norm();
  if (n <= limit) return false;
  v *= limit / n;
  return true;
}

}  // namespace

msg::VelocityCommand holdCommand(std::uint64_t uav_id, std::uint64_t source_id, std::int64_t stamp_ns,
                                 const std::string& reason) {
  msg::VelocityCommand c;
  c.uav_id = uav_id;
  c.source_id = source_id;
  c.stamp_ns = stamp_ns;
  c.mode = msg::CommandMode::kHold;
  c.reason = reason;
  return c;
}

msg::VelocityCommand commandFor(const msg::UavError& error, const Eigen::Vector3d& s_11, const ServoGains& gains,
                                std::uint64_t source_id) {
  if (error.status == msg::UavStatus::kLost)
    return holdCommand(error.uav_id, source_id, error.stamp_ns, "lost: " + error.detail);
  if (error.status == msg::UavStatus::kAmbiguous)
    return holdCommand(error.uav_id, source_id, error.stamp_ns, "ambiguous: " + error.detail);
  const Eigen::Vector3d e_v(error.e_v.data()), m_e(error.m_e.data());
  const Eigen::Matrix3d R_prime = matrixOf(error.R_prime), R_rd = matrixOf(error.R_rd);
  const double z = error.reference_depth_m * std::exp(m_e.z());
  Eigen::Matrix3d L_inv;
  L_inv << 1, 0, m_e.x(), 0, 1, m_e.y(), 0, 0, 1;
  const Eigen::Vector3d p_dot = -gains.lambda_v * z * (L_inv * e_v);
  const Eigen::AngleAxisd turn(R_prime * R_rd.transpose());
  const Eigen::Vector3d w = -gains.lambda_w * turn.angle() * turn.axis();
  const Eigen::Vector3d v_origin = p_dot - w.cross(R_prime * s_11);
  Eigen::Vector3d v_F = R_prime.transpose() * v_origin, w_F = R_prime.transpose() * w;
  msg::VelocityCommand c;
  c.uav_id = error.uav_id;
  c.source_id = source_id;
  c.stamp_ns = error.stamp_ns;
  if (!v_F.allFinite() || !w_F.allFinite()) return holdCommand(error.uav_id, source_id, error.stamp_ns, "non-finite law");
  c.mode = msg::CommandMode::kSteer;
  const bool sat_v = saturate(v_F, gains.max_linear_mps);
  const bool sat_w = saturate(w_F, gains.max_angular_radps);
  c.saturated = sat_v || sat_w;
  for (int i = 0; i < 3; ++i) {
    c.linear_mps[static_cast<std::size_t>(i)] = v_F[i];
    c.angular_radps[static_cast<std::size_t>(i)] = w_F[i];
  }
  return c;
}

}  // namespace daisy::services::servo
