#pragma once
/// Checks every received sample before a service sees it. A sample that fails is dropped and
/// counted by the reader (transport/reader.hpp); nothing here throws.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "transport/messages.hpp"

namespace daisy::transport {

/// Why a received sample was dropped.
enum class DropReason : std::uint8_t {
  kZeroStamp,               ///< stamp_ns <= 0
  kNonFinite,               ///< NaN or infinity in a pose, covariance or other real field
  kBadQuaternion,           ///< a pose quaternion whose norm is not 1 (tolerance kQuaternionNormTolerance)
  kCovarianceNotSymmetric,  ///< |C_ij - C_ji| above kSymmetryTolerance * max(1, max|C|)
  kCovarianceNotPsd,        ///< smallest eigenvalue below -kPsdTolerance * max(1, max|C|)
  kImageSizeMismatch,       ///< pixels.size() != height * step, or step < width * channels * depth
  kBadEncoding,             ///< image encoding not one of mono8, mono16, rgb8, bgr8, rgba8, bgra8
  kQueueOverflow,           ///< a reader without callback whose take() queue was full (oldest dropped)
};
inline constexpr std::size_t kDropReasonCount = 8;

/// Short stable name of a reason ("zero_stamp", "non_finite", ...).
std::string_view dropReasonName(DropReason reason);

inline constexpr double kQuaternionNormTolerance = 1e-6;
inline constexpr double kSymmetryTolerance = 1e-9;
inline constexpr double kPsdTolerance = 1e-9;

/// Result of a check: ok, or the first rule the sample breaks.
struct Validation {
  bool ok = true;
  DropReason reason = DropReason::kZeroStamp;
  static Validation pass() { return {}; }
  static Validation fail(DropReason r) { return {false, r}; }
};

/// Bytes per pixel of an encoding, 0 if unknown.
std::size_t bytesPerPixel(std::string_view encoding);

/// Checks a pose: finite, unit quaternion.
Validation validatePose(const msg::Pose& pose);
/// Checks a row-major 6x6 covariance: finite, symmetric, positive semi-definite.
Validation validateCovariance(const std::array<double, 36>& covariance);

Validation validateMessage(const msg::Image& m);
Validation validateMessage(const msg::CameraInfo& m);
Validation validateMessage(const msg::FrameFeatures& m);
Validation validateMessage(const msg::HomographyEstimate& m);
Validation validateMessage(const msg::VehiclePose& m);
Validation validateMessage(const msg::TargetEstimate& m);
Validation validateMessage(const msg::UavHomography& m);
Validation validateMessage(const msg::UavError& m);
Validation validateMessage(const msg::VelocityCommand& m);
Validation validateMessage(const msg::Odometry& m);
Validation validateMessage(const msg::SimTruth& m);
Validation validateMessage(const msg::Heartbeat& m);

}  // namespace daisy::transport
