#include "transport/validation.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "transport/message_traits.hpp"

namespace daisy::transport {
namespace {

template <std::size_t N>
bool allFinite(const std::array<double, N>& values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

bool allFinite(const std::vector<double>& values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

Validation checkStamp(std::int64_t stamp_ns) {
  return stamp_ns > 0 ? Validation::pass() : Validation::fail(DropReason::kZeroStamp);
}

}  // namespace

std::string_view dropReasonName(DropReason reason) {
  switch (reason) {
    case DropReason::kZeroStamp: return "zero_stamp";
    case DropReason::kNonFinite: return "non_finite";
    case DropReason::kBadQuaternion: return "bad_quaternion";
    case DropReason::kCovarianceNotSymmetric: return "covariance_not_symmetric";
    case DropReason::kCovarianceNotPsd: return "covariance_not_psd";
    case DropReason::kImageSizeMismatch: return "image_size_mismatch";
    case DropReason::kBadEncoding: return "bad_encoding";
    case DropReason::kQueueOverflow: return "queue_overflow";
  }
  return "unknown";
}

const char* typeName(MessageType type) {
  return visitMessageType(
      type, [](auto tag) -> const char* { return MessageTraits<typename decltype(tag)::Type>::kTypeName; },
      []() -> const char* { return ""; });
}

std::size_t bytesPerPixel(std::string_view encoding) {
  if (encoding == "mono8") return 1;
  if (encoding == "mono16") return 2;
  if (encoding == "rgb8" || encoding == "bgr8") return 3;
  if (encoding == "rgba8" || encoding == "bgra8") return 4;
  return 0;
}

Validation validatePose(const msg::Pose& pose) {
  if (!allFinite(pose.position_m) || !allFinite(pose.quaternion_wxyz)) {
    return Validation::fail(DropReason::kNonFinite);
  }
  double norm2 = 0.0;
  for (double q : pose.quaternion_wxyz) norm2 += q * q;
  if (std::abs(std::sqrt(norm2) - 1.0) > kQuaternionNormTolerance) {
    return Validation::fail(DropReason::kBadQuaternion);
  }
  return Validation::pass();
}

Validation validateCovariance(const std::array<double, 36>& covariance) {
  if (!allFinite(covariance)) return Validation::fail(DropReason::kNonFinite);
  const Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>> C(covariance.data());
  const double scale = std::max(1.0, C.cwiseAbs().maxCoeff());
  if ((C - C.transpose()).cwiseAbs().maxCoeff() > kSymmetryTolerance * scale) {
    return Validation::fail(DropReason::kCovarianceNotSymmetric);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> solver(C, Eigen::EigenvaluesOnly);
  if (solver.info() != Eigen::Success || solver.eigenvalues().minCoeff() < -kPsdTolerance * scale) {
    return Validation::fail(DropReason::kCovarianceNotPsd);
  }
  return Validation::pass();
}

Validation validateMessage(const msg::Image& m) {
  if (auto v = checkStamp(m.stamp_ns); !v.ok) return v;
  const std::size_t bpp = bytesPerPixel(m.encoding);
  if (bpp == 0) return Validation::fail(DropReason::kBadEncoding);
  const std::uint64_t min_step = std::uint64_t{m.width_px} * bpp;
  if (m.width_px == 0 || m.height_px == 0 || m.step_bytes < min_step ||
      m.pixels.size() != std::uint64_t{m.height_px} * m.step_bytes) {
    return Validation::fail(DropReason::kImageSizeMismatch);
  }
  return Validation::pass();
}

Validation validateMessage(const msg::CameraInfo& m) {
  if (auto v = checkStamp(m.stamp_ns); !v.ok) return v;
  if (!std::isfinite(m.fx_px) || !std::isfinite(m.fy_px) || !std::isfinite(m.cx_px) ||
      !std::isfinite(m.cy_px) || !std::isfinite(m.skew_px) || !allFinite(m.distortion)) {
    return Validation::fail(DropReason::kNonFinite);
  }
  return validatePose(m.T_V_C);
}

Validation validateMessage(const msg::FrameFeatures& m) {
  if (auto v = checkStamp(m.stamp_ns); !v.ok) return v;
  for (const auto& target : m.targets) {
    if (!allFinite(target.corners_px) || !allFinite(target.corner_covariance_px2)) {
      return Validation::fail(DropReason::kNonFinite);
    }
  }
  return Validation::pass();
}

Validation validateMessage(const msg::HomographyEstimate& m) {
  if (auto v = checkStamp(m.stamp_ns); !v.ok) return v;
  if (!allFinite(m.G) || !allFinite(m.H) || !allFinite(m.G_plane) || !std::isfinite(m.alpha) || !std::isfinite(m.reference_distance_m) ||
      !std::isfinite(m.margin)) {
    return Validation::fail(DropReason::kNonFinite);
  }
  for (const auto& c : m.candidates) {
    if (!allFinite(c.R) || !allFinite(c.x_h) || !allFinite(c.n) ||
        !std::isfinite(c.reprojection_error_px)) {
      return Validation::fail(DropReason::kNonFinite);
    }
  }
  return Validation::pass();
}

Validation validateMessage(const msg::VehiclePose& m) {
  if (auto v = checkStamp(m.stamp_ns); !v.ok) return v;
  if (auto v = validatePose(m.T_G_V); !v.ok) return v;
  if (!std::isfinite(m.coasted_s)) return Validation::fail(DropReason::kNonFinite);
  return validateCovariance(m.covariance);
}

Validation validateMessage(const msg::Odometry& m) {
  if (auto v = checkStamp(m.stamp_ns); !v.ok) return v;
  if (auto v = validatePose(m.T_O_V); !v.ok) return v;
  if (!allFinite(m.linear_mps) || !allFinite(m.angular_radps)) return Validation::fail(DropReason::kNonFinite);
  return validateCovariance(m.covariance);
}

Validation validateMessage(const msg::TargetEstimate& m) {
  if (auto v = checkStamp(m.stamp_ns); !v.ok) return v;
  if (!std::isfinite(m.size_m)) return Validation::fail(DropReason::kNonFinite);
  if (auto v = validatePose(m.T_G_T); !v.ok) return v;
  return validateCovariance(m.covariance);
}

namespace {
bool finiteObservation(const msg::TargetObservation& t) {
  return allFinite(t.corners_px) && allFinite(t.corner_covariance_px2);
}
bool finitePlane(const msg::UavPlaneHomography& h) {
  const auto finiteCandidate = [](const msg::DecompositionCandidate& c) {
    return allFinite(c.R) && allFinite(c.x_h) && allFinite(c.n) && std::isfinite(c.reprojection_error_px);
  };
  if (!allFinite(h.G) || !allFinite(h.H) || !allFinite(h.alpha) || !std::isfinite(h.margin) ||
      !finiteCandidate(h.known_normal))
    return false;
  for (const auto& c : h.candidates)
    if (!finiteCandidate(c)) return false;
  return true;
}
}  // namespace

Validation validateMessage(const msg::UavHomography& m) {
  if (auto v = checkStamp(m.stamp_ns); !v.ok) return v;
  if (!finiteObservation(m.drone) || !finiteObservation(m.reference) || !finiteObservation(m.desired) ||
      !finiteObservation(m.reference_apriori) || !allFinite(m.R_star_r) || !std::isfinite(m.reference_depth_m) ||
      !finitePlane(m.G) || !finitePlane(m.G_rd) || !finitePlane(m.G_r)) {
    return Validation::fail(DropReason::kNonFinite);
  }
  return Validation::pass();
}

Validation validateMessage(const msg::UavError& m) {
  if (auto v = checkStamp(m.stamp_ns); !v.ok) return v;
  if (!allFinite(m.e_v) || !allFinite(m.e_omega) || !allFinite(m.R_prime) || !allFinite(m.R_rd) ||
      !allFinite(m.m_e) || !std::isfinite(m.reference_depth_m) || !allFinite(m.depth_ratios)) {
    return Validation::fail(DropReason::kNonFinite);
  }
  return validateCovariance(m.covariance);
}

Validation validateMessage(const msg::VelocityCommand& m) {
  if (auto v = checkStamp(m.stamp_ns); !v.ok) return v;
  if (!allFinite(m.linear_mps) || !allFinite(m.angular_radps)) return Validation::fail(DropReason::kNonFinite);
  return Validation::pass();
}

Validation validateMessage(const msg::SimTruth& m) {
  if (auto v = checkStamp(m.stamp_ns); !v.ok) return v;
  if (!allFinite(m.linear_velocity_mps) || !allFinite(m.angular_velocity_radps)) {
    return Validation::fail(DropReason::kNonFinite);
  }
  return validatePose(m.T_G_E);
}

Validation validateMessage(const msg::Heartbeat& m) { return checkStamp(m.stamp_ns); }

}  // namespace daisy::transport
