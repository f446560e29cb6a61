#pragma once
// The bad and good samples of each validation case, as plain messages.

#include <limits>

#include "raw_writer.hpp"
#include "test_samples.hpp"

namespace daisy::transport::testing {

inline msg::VehiclePose badVehiclePose(BadCase c) {
  msg::VehiclePose m = makeSample<msg::VehiclePose>(1, 1);
  if (c == BadCase::kNanPose) m.T_G_V.position_m[2] = std::numeric_limits<double>::quiet_NaN();
  if (c == BadCase::kIndefiniteCovariance) m.covariance[5 * 6 + 5] = -1.0;
  if (c == BadCase::kZeroStamp) m.stamp_ns = 0;
  return m;
}

inline msg::TargetEstimate badTargetEstimate() {
  msg::TargetEstimate m = makeSample<msg::TargetEstimate>(1, 1);
  m.covariance[2 * 6 + 4] += 0.01;  // (2,4) != (4,2)
  return m;
}

inline msg::Image badImage() {
  msg::Image m = makeSample<msg::Image>(1, 1);
  m.pixels.resize(m.pixels.size() - 3);  // one pixel short of height * step
  return m;
}

}  // namespace daisy::transport::testing
