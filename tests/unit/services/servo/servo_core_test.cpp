// The servo's law on its own: a drone flown by its commands (a rigid body, the twist of F in F) reaches the
// desired pose from anywhere in view, exponentially; saturation keeps the direction; a lost or ambiguous
// drone is held.
#include "servo/servo_core.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "geometry/uav_regulation.hpp"

namespace daisy::services::servo {
namespace {

using Pose = Eigen::Isometry3d;

/// The regulation error of F (in I_R) against F_d, from the true geometry, as the fusion service sends it.
msg::UavError errorOf(const Pose& T_IR_F, const Pose& T_IR_Fd, const Eigen::Vector3d& s_1, double z_star_r1) {
  Pose T_IR_Fstar = Pose::Identity();  // the reference object, its point 1 at depth z*_r1
  T_IR_Fstar.translation() = Eigen::Vector3d(0, 0, z_star_r1) - s_1;
  const auto truth = geometry::uav::regulationErrorFromGeometry(T_IR_F, T_IR_Fd, T_IR_Fstar, s_1, s_1);
  msg::UavError e;
  e.uav_id = 7;
  e.stamp_ns = 1;
  e.status = msg::UavStatus::kTracked;
  const Eigen::Vector3d p = T_IR_F * s_1;
  for (int i = 0; i < 3; ++i) {
    e.e_v[static_cast<std::size_t>(i)] = truth.e_v[i];
    e.e_omega[static_cast<std::size_t>(i)] = truth.e_w[i];
  }
  const Eigen::Vector3d m_e(p.x() / p.z(), p.y() / p.z(), std::log(p.z() / z_star_r1));
  for (int i = 0; i < 3; ++i) e.m_e[static_cast<std::size_t>(i)] = m_e[i];
  e.reference_depth_m = z_star_r1;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      e.R_prime[static_cast<std::size_t>(3 * r + c)] = T_IR_F.linear()(r, c);
      e.R_rd[static_cast<std::size_t>(3 * r + c)] = T_IR_Fd.linear()(r, c);
    }
  return e;
}

/// F moved by the twist (v, w) of F in F for dt.
Pose fly(const Pose& T_IR_F, const msg::VelocityCommand& c, double dt) {
  const Eigen::Vector3d v(c.linear_mps.data()), w(c.angular_radps.data());
  Pose step = Pose::Identity();
  if (w.norm() > 0) step.linear() = Eigen::AngleAxisd(w.norm() * dt, w.normalized()).toRotationMatrix();
  step.translation() = v * dt;
  return T_IR_F * step;
}

Pose randomPose(std::mt19937& rng, const Pose& around, double position_m, double angle_rad) {
  std::uniform_real_distribution<double> u(-1, 1);
  Pose T = around;
  T.translation() += position_m * Eigen::Vector3d(u(rng), u(rng), u(rng));
  T.linear() = Eigen::AngleAxisd(angle_rad * u(rng), Eigen::Vector3d(u(rng), u(rng), 1).normalized()) * around.linear();
  return T;
}

TEST(ServoLaw, EveryDroneConvergesExponentiallyToItsDesiredPose) {
  std::mt19937 rng(3);
  const Eigen::Vector3d s_1(-0.4, -0.4, 0);  // point 1 of the target in F
  ServoGains gains;
  for (int trial = 0; trial < 20; ++trial) {
    Pose T_IR_Fd = Pose::Identity();
    T_IR_Fd.translation() << 0.3, -0.2, 4.5;  // 4.5 m below a down-looking I_R
    T_IR_Fd = randomPose(rng, T_IR_Fd, 1.0, 0.5);
    Pose T_IR_F = randomPose(rng, T_IR_Fd, 1.0, 0.6);
    const double dt = 1.0 / 30;
    double norm_at_10s = 0;
    for (int k = 0; k < 30 * 30; ++k) {
      const msg::VelocityCommand c = commandFor(errorOf(T_IR_F, T_IR_Fd, s_1, 6.0), s_1, gains, 1);
      ASSERT_EQ(c.mode, msg::CommandMode::kSteer);
      EXPECT_LE(Eigen::Vector3d(c.linear_mps.data()).norm(), gains.max_linear_mps + 1e-12);
      EXPECT_LE(Eigen::Vector3d(c.angular_radps.data()).norm(), gains.max_angular_radps + 1e-12);
      T_IR_F = fly(T_IR_F, c, dt);
      if (k == 30 * 10) norm_at_10s = (T_IR_F.translation() - T_IR_Fd.translation()).norm();
    }
    const msg::UavError last = errorOf(T_IR_F, T_IR_Fd, s_1, 6.0);
    EXPECT_LT(Eigen::Vector3d(last.e_v.data()).norm(), 1e-5) << "trial " << trial;
    EXPECT_LT(Eigen::Vector3d(last.e_omega.data()).norm(), 1e-5) << "trial " << trial;
    EXPECT_LT((T_IR_F.translation() - T_IR_Fd.translation()).norm(), 1e-4) << "trial " << trial;
    EXPECT_LT((T_IR_F.translation() - T_IR_Fd.translation()).norm(), norm_at_10s) << "trial " << trial;
  }
}

TEST(ServoLaw, SaturationScalesTheCommandKeepingItsDirection) {
  const Eigen::Vector3d s_1(-0.4, -0.4, 0);
  Pose T_IR_Fd = Pose::Identity();
  T_IR_Fd.translation() << 0, 0, 4.5;
  Pose T_IR_F = T_IR_Fd;
  T_IR_F.translation() += Eigen::Vector3d(1.5, 0, 0);
  ServoGains loose;
  loose.max_linear_mps = 100;
  const auto free_command = commandFor(errorOf(T_IR_F, T_IR_Fd, s_1, 6.0), s_1, loose, 1);
  const auto limited = commandFor(errorOf(T_IR_F, T_IR_Fd, s_1, 6.0), s_1, ServoGains{}, 1);
  EXPECT_FALSE(free_command.saturated);
  EXPECT_TRUE(limited.saturated);
  const Eigen::Vector3d a(free_command.linear_mps.data()), b(limited.linear_mps.data());
  EXPECT_NEAR(b.norm(), ServoGains{}.max_linear_mps, 1e-12);
  EXPECT_NEAR(a.normalized().dot(b.normalized()), 1.0, 1e-12);
  EXPECT_LT(a.x(), 0);  // back toward the goal
}

TEST(ServoLaw, ALostOrAmbiguousDroneIsHeldWithTheReason) {
  msg::UavError e;
  e.uav_id = 3;
  e.stamp_ns = 9;
  e.e_v = {0.5, 0.5, 0.5};
  for (auto status : {msg::UavStatus::kLost, msg::UavStatus::kAmbiguous}) {
    e.status = status;
    e.detail = "why";
    const auto c = commandFor(e, Eigen::Vector3d::Zero(), ServoGains{}, 1);
    EXPECT_EQ(c.mode, msg::CommandMode::kHold);
    EXPECT_EQ(Eigen::Vector3d(c.linear_mps.data()).norm(), 0.0);
    EXPECT_EQ(Eigen::Vector3d(c.angular_radps.data()).norm(), 0.0);
    EXPECT_NE(c.reason.find("why"), std::string::npos);
    EXPECT_EQ(c.stamp_ns, 9);
  }
}

}  // namespace
}  // namespace daisy::services::servo
