#pragma once
/// The servo's control law: a drone's regulation errors (daisy/uav/error, expressed in the a-priori view
/// I_R) to a velocity command. 2½-D visual servoing (E. Malis, F. Chaumette, S. Boudet, "2 1/2 D visual
/// servoing", IEEE Trans. Robotics and Automation 15(2), 1999), the UAV paper's own lineage, with the
/// paper's error definitions (seeds/001, eqs. (38)-(41)):
///
///   translation: m_e = (x'/z', y'/z', ln(z'/z*_r1)) of the drone's point 1 in I_R moves with
///     ṁ_e = (1/z') L(m') ṗ,  L = [1 0 -x; 0 1 -y; 0 0 1], so ṗ = -λ_v z' L⁻¹ e_v gives ė_v = -λ_v e_v;
///   rotation: ω = -λ_ω θu(R' R_rdᵀ) in I_R, so the angle between R' and R_rd decays as e^(-λ_ω t) and
///     e_ω = q_v(R') - q_v(R_rd) goes to zero with it.
///
/// z' = z*_r1 exp(m_e,3) needs only the goal. Point 1's velocity ṗ is turned into the velocity of the
/// target frame's origin (ṗ - ω × R' s_11) and everything into F (Rᵀ), the frame the drone flies in.
/// Both laws are exponentially stable for any I_R, and I_R is fixed, so the mothership's own motion
/// does not enter. Each part is saturated by scaling (direction kept).

#include <Eigen/Core>
#include <cstdint>

#include "transport/messages.hpp"

namespace daisy::services::servo {

struct ServoGains {
  double lambda_v = 0.5;            ///< 1/s
  double lambda_w = 0.5;            ///< 1/s
  double max_linear_mps = 0.5;
  double max_angular_radps = 0.5;
};

/// The command for one error sample. `s_11` is the drone target's point 1 in F (metres). A lost or
/// ambiguous drone gets a hold (zero velocity) with the error's detail as the reason.
msg::VelocityCommand commandFor(const msg::UavError& error, const Eigen::Vector3d& s_11, const ServoGains& gains,
                                std::uint64_t source_id);

/// A hold command (zero velocity) for `uav_id`.
msg::VelocityCommand holdCommand(std::uint64_t uav_id, std::uint64_t source_id, std::int64_t stamp_ns,
                                 const std::string& reason);

}  // namespace daisy::services::servo
