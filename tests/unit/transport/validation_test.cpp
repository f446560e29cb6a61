#include "transport/validation.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <set>

#include "test_samples.hpp"

namespace daisy::transport {
namespace {

using testing::makeSample;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void expectDropped(const Validation& v, DropReason reason) {
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.reason, reason) << dropReasonName(v.reason);
}

template <class T>
class ValidationAll : public ::testing::Test {};
using AllMessages = ::testing::Types<msg::Image, msg::CameraInfo, msg::FrameFeatures, msg::HomographyEstimate,
                                     msg::VehiclePose, msg::Odometry, msg::TargetEstimate, msg::UavHomography, msg::UavError, msg::VelocityCommand, msg::SimTruth,
                                     msg::Heartbeat>;
TYPED_TEST_SUITE(ValidationAll, AllMessages);

TYPED_TEST(ValidationAll, AcceptsAGoodSample) { EXPECT_TRUE(validateMessage(makeSample<TypeParam>(1, 1)).ok); }

TYPED_TEST(ValidationAll, RejectsZeroStamp) {
  auto m = makeSample<TypeParam>(1, 1);
  m.stamp_ns = 0;
  expectDropped(validateMessage(m), DropReason::kZeroStamp);
  m.stamp_ns = -5;
  expectDropped(validateMessage(m), DropReason::kZeroStamp);
}

TEST(Validation, RejectsNaNInPosePosition) {
  auto m = makeSample<msg::VehiclePose>(1, 1);
  m.T_G_V.position_m[1] = kNaN;
  expectDropped(validateMessage(m), DropReason::kNonFinite);
}

TEST(Validation, RejectsInfinityInPoseQuaternion) {
  auto m = makeSample<msg::TargetEstimate>(1, 1);
  m.T_G_T.quaternion_wxyz[0] = std::numeric_limits<double>::infinity();
  expectDropped(validateMessage(m), DropReason::kNonFinite);
}

TEST(Validation, RejectsNaNInEveryPoseCarryingType) {
  auto info = makeSample<msg::CameraInfo>(1, 1);
  info.T_V_C.position_m[0] = kNaN;
  expectDropped(validateMessage(info), DropReason::kNonFinite);
  auto truth = makeSample<msg::SimTruth>(1, 1);
  truth.T_G_E.quaternion_wxyz[3] = kNaN;
  expectDropped(validateMessage(truth), DropReason::kNonFinite);
}

TEST(Validation, RejectsNonUnitQuaternion) {
  auto m = makeSample<msg::VehiclePose>(1, 1);
  m.T_G_V.quaternion_wxyz = {1.0, 0.1, 0.0, 0.0};
  expectDropped(validateMessage(m), DropReason::kBadQuaternion);
}

TEST(Validation, RejectsAsymmetricCovariance) {
  auto m = makeSample<msg::VehiclePose>(1, 1);
  m.covariance[1] += 1e-3;  // (0,1) but not (1,0)
  expectDropped(validateMessage(m), DropReason::kCovarianceNotSymmetric);
}

TEST(Validation, RejectsIndefiniteCovariance) {
  auto m = makeSample<msg::TargetEstimate>(1, 1);
  m.covariance[3 * 6 + 3] = -0.5;  // symmetric, one negative eigenvalue
  expectDropped(validateMessage(m), DropReason::kCovarianceNotPsd);
}

TEST(Validation, AcceptsSingularPsdCovariance) {
  std::array<double, 36> c{};
  c[0] = 1.0;  // rank one: a 3-DoF estimate leaves the other axes at zero
  EXPECT_TRUE(validateCovariance(c).ok);
}

TEST(Validation, RejectsNaNInCovariance) {
  auto m = makeSample<msg::VehiclePose>(1, 1);
  m.covariance[7] = kNaN;
  expectDropped(validateMessage(m), DropReason::kNonFinite);
}

TEST(Validation, RejectsImageWithTooFewBytes) {
  auto m = makeSample<msg::Image>(1, 1);
  m.pixels.pop_back();
  expectDropped(validateMessage(m), DropReason::kImageSizeMismatch);
}

TEST(Validation, RejectsImageWithTooManyBytes) {
  auto m = makeSample<msg::Image>(1, 1);
  m.pixels.push_back(0);
  expectDropped(validateMessage(m), DropReason::kImageSizeMismatch);
}

TEST(Validation, RejectsImageWhoseStepIsShorterThanARow) {
  msg::Image m = makeSample<msg::Image>(1, 1);
  m.step_bytes = m.width_px * 3 - 1;
  m.pixels.resize(std::size_t{m.step_bytes} * m.height_px);
  expectDropped(validateMessage(m), DropReason::kImageSizeMismatch);
}

TEST(Validation, AcceptsPackedVgaRgbImage) {
  msg::Image m;
  m.stamp_ns = 1;
  m.width_px = 640;
  m.height_px = 480;
  m.step_bytes = 640 * 3;
  m.encoding = "rgb8";
  m.pixels.resize(921600);
  EXPECT_TRUE(validateMessage(m).ok);
}

TEST(Validation, RejectsUnknownEncoding) {
  auto m = makeSample<msg::Image>(1, 1);
  m.encoding = "yuv422";
  expectDropped(validateMessage(m), DropReason::kBadEncoding);
}

TEST(Validation, RejectsNaNInHomographyAndFeatures) {
  auto h = makeSample<msg::HomographyEstimate>(1, 1);
  h.candidates[1].n[2] = kNaN;
  expectDropped(validateMessage(h), DropReason::kNonFinite);
  auto f = makeSample<msg::FrameFeatures>(1, 1);
  f.targets[2].corners_px[5] = kNaN;
  expectDropped(validateMessage(f), DropReason::kNonFinite);
  auto u = makeSample<msg::UavError>(1, 1);
  u.e_omega[0] = kNaN;
  expectDropped(validateMessage(u), DropReason::kNonFinite);
  auto c = makeSample<msg::VelocityCommand>(1, 1);
  c.angular_radps[2] = kNaN;
  expectDropped(validateMessage(c), DropReason::kNonFinite);
  for (int part = 0; part < 3; ++part) {
    auto h3 = makeSample<msg::UavHomography>(1, 1);
    msg::UavPlaneHomography* planes[] = {&h3.G, &h3.G_rd, &h3.G_r};
    EXPECT_TRUE(validateMessage(h3).ok);
    planes[part]->candidates.back().x_h[1] = kNaN;
    expectDropped(validateMessage(h3), DropReason::kNonFinite);
  }
  auto h3 = makeSample<msg::UavHomography>(2, 1);
  h3.reference_apriori.corners_px[7] = kNaN;
  expectDropped(validateMessage(h3), DropReason::kNonFinite);
}

TEST(Validation, EveryReasonHasADistinctName) {
  std::set<std::string_view> names;
  for (std::size_t i = 0; i < kDropReasonCount; ++i) names.insert(dropReasonName(static_cast<DropReason>(i)));
  EXPECT_EQ(names.size(), kDropReasonCount);
  EXPECT_EQ(names.count("unknown"), 0u);
}

}  // namespace
}  // namespace daisy::transport
