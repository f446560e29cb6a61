#pragma once
/// The wheel odometry the simulator publishes for a ground vehicle (daisy/vehicle/odometry), with the
/// noise of its scenario::WheelOdometry. Each sample's motion since the previous one is the true motion
/// D_true = T_G_V(prev)⁻¹ T_G_V(now) with the error the fusion assumes (localization/odometry.hpp):
/// D = D_true exp(ε), ε = n Δt, n ~ N(0, Σ) drawn per sample, Σ = diag(σ_v², σ_v², 0, 0, 0, σ_ω²) with
/// σ_v and σ_ω from the true speeds over the interval (a robot's wheels: z, roll and pitch exact).
/// T_O_V integrates D from the identity at the first sample.

#include <cstdint>
#include <optional>
#include <random>

#include "scenario/scenario.hpp"
#include "transport/messages.hpp"

namespace daisy::sim {

class WheelOdometrySim {
 public:
  /// Precondition: vehicle.odometry is set. `source_id` names the odometry source on the wire.
  WheelOdometrySim(const scenario::Vehicle& vehicle, std::uint64_t source_id);

  /// The sample at `stamp_ns` with the vehicle truly at T_G_V (stamps increasing).
  msg::Odometry sampleAt(std::int64_t stamp_ns, const geometry::Pose& T_G_V);

 private:
  scenario::WheelOdometry noise_;
  std::uint64_t vehicle_id_;
  std::uint64_t source_id_;
  std::mt19937_64 random_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::optional<std::pair<std::int64_t, geometry::Pose>> previous_;  ///< stamp and true pose
  geometry::Pose T_O_V_ = geometry::Pose::Identity();
};

}  // namespace daisy::sim
