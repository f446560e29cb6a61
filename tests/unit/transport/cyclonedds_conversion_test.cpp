// Round trips of every message type through the idlc C types: plain -> C view -> plain.

#include <gtest/gtest.h>

#include "test_samples.hpp"
#include "transport/cyclonedds/cyclonedds_convert.hpp"

namespace daisy::transport {
namespace {

using testing::makeSample;

template <class T>
class CycloneConversion : public ::testing::Test {};

using AllMessages = ::testing::Types<msg::Image, msg::CameraInfo, msg::FrameFeatures, msg::HomographyEstimate,
                                     msg::VehiclePose, msg::TargetEstimate, msg::UavHomography, msg::UavError, msg::VelocityCommand, msg::SimTruth,
                                     msg::Heartbeat>;
TYPED_TEST_SUITE(CycloneConversion, AllMessages);

TYPED_TEST(CycloneConversion, RoundTripIsExact) {
  using C = typename cyclonedds::CycloneTypes<TypeParam>::Type;
  for (std::uint64_t key : {0ULL, 3ULL, 0xFFFFFFFFULL}) {
    const TypeParam original = makeSample<TypeParam>(key, 7);
    C c{};
    cyclonedds::CycloneScratch scratch;
    cyclonedds::toCyclone(original, c, scratch);
    TypeParam back;
    cyclonedds::fromCyclone(c, back);
    EXPECT_EQ(back, original) << "key " << key;
  }
}

TEST(CycloneConversion, WriteViewPointsIntoTheMessage) {
  const msg::Image image = makeSample<msg::Image>(1, 1);
  daisy_Image c{};
  cyclonedds::CycloneScratch scratch;
  cyclonedds::toCyclone(image, c, scratch);
  EXPECT_EQ(c.pixels._buffer, image.pixels.data());
  EXPECT_FALSE(c.pixels._release);
  EXPECT_EQ(c.pixels._length, image.pixels.size());
}

TEST(CycloneConversion, KeyOnlySampleWithNullStringsGivesEmptyStrings) {
  daisy_TargetEstimate c{};
  c.target_id = 4;
  c.source_id = 9;
  msg::TargetEstimate back;
  cyclonedds::fromCyclone(c, back);
  EXPECT_EQ(back.target_id, 4u);
  EXPECT_EQ(back.source_id, 9u);
  EXPECT_TRUE(back.target_name.empty());
  EXPECT_TRUE(back.family.empty());
}

}  // namespace
}  // namespace daisy::transport
