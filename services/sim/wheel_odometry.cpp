#include "sim/wheel_odometry.hpp"

#include <Eigen/Dense>

#include "geometry/rotation.hpp"
#include "runtime/ids.hpp"
#include "runtime/matrix_message.hpp"
#include "runtime/pose_message.hpp"

namespace daisy::sim {

WheelOdometrySim::WheelOdometrySim(const scenario::Vehicle& vehicle, std::uint64_t source_id)
    : noise_(vehicle.odometry.value()),
      vehicle_id_(runtime::stableId(vehicle.id)),
      source_id_(source_id),
      random_(noise_.seed ^ vehicle_id_) {}

msg::Odometry WheelOdometrySim::sampleAt(std::int64_t stamp_ns, const geometry::Pose& T_G_V) {
  msg::Odometry out;
  out.vehicle_id = vehicle_id_;
  out.source_id = source_id_;
  out.stamp_ns = stamp_ns;
  if (previous_ && stamp_ns > previous_->first) {
    const double dt = static_cast<double>(stamp_ns - previous_->first) * 1e-9;
    const geometry::Pose D_true = previous_->second.inverse() * T_G_V;
    const double speed = D_true.translation().norm() / dt;
    const double turn_rate = geometry::rotationAngle(D_true.linear()) / dt;
    const double sigma_v = noise_.linear_sigma_mps + noise_.linear_sigma_fraction * speed;
    const double sigma_w =
        noise_.angular_sigma_radps + noise_.angular_sigma_fraction * turn_rate + noise_.angular_sigma_per_m * speed;
    Eigen::Matrix<double, 6, 6> sigma = Eigen::Matrix<double, 6, 6>::Zero();
    sigma(0, 0) = sigma(1, 1) = sigma_v * sigma_v;
    sigma(5, 5) = sigma_w * sigma_w;
    // ε = n Δt, applied on the right in V at the sample.
    const Eigen::Vector3d rho(sigma_v * normal_(random_) * dt, sigma_v * normal_(random_) * dt, 0);
    const Eigen::Vector3d phi(0, 0, sigma_w * normal_(random_) * dt);
    geometry::Pose error = geometry::Pose::Identity();
    error.translation() = rho;
    error.linear() = geometry::expSO3(phi);
    const geometry::Pose D = D_true * error;
    T_O_V_ = T_O_V_ * D;
    const Eigen::Vector3d v = D.translation() / dt, w = geometry::logSO3(D.linear()) / dt;
    out.linear_mps = {v.x(), v.y(), v.z()};
    out.angular_radps = {w.x(), w.y(), w.z()};
    out.covariance = runtime::rowMajor(sigma);
  }
  out.T_O_V = runtime::toMessage(T_O_V_);
  previous_ = std::make_pair(stamp_ns, T_G_V);
  return out;
}

}  // namespace daisy::sim
