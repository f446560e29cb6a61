// Round trips of every message type through the idlc C types: plain -> C view -> plain.

#include <gtest/gtest.h>

#include <vector>

#include "test_samples.hpp"
#include "transport/cyclonedds/cyclonedds_convert.hpp"
#include "cyclone_cdr.hpp"
#include "transport/image_cdr.hpp"

namespace daisy::transport {
namespace {

using testing::makeSample;

template <class T>
class CycloneConversion : public ::testing::Test {};

using AllMessages = ::testing::Types<msg::Image, msg::CameraInfo, msg::FrameFeatures, msg::HomographyEstimate,
                                     msg::VehiclePose, msg::Odometry, msg::TargetEstimate, msg::UavHomography, msg::UavError, msg::VelocityCommand, msg::SimTruth,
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

TEST(CycloneImageFromCdr, ReadsWhatCycloneWritesInEveryPlainEncoding) {
  for (unsigned char kind : {0, 1, 6, 7}) {
    const msg::Image original = testing::makeSample<msg::Image>(5, 2);
    const std::vector<unsigned char> cdr = cycloneCdr(original, kind);
    msg::Image back;
    ASSERT_TRUE(imageFromCdr(cdr.data(), cdr.size(), back)) << "encoding " << int(kind);
    EXPECT_EQ(back, original) << "encoding " << int(kind);
  }
}

TEST(CycloneImageFromCdr, RefusesEveryTruncationAndOtherEncodings) {
  const std::vector<unsigned char> cdr = cycloneCdr(testing::makeSample<msg::Image>(1, 1), 1);
  for (std::size_t size = 0; size < cdr.size(); ++size) {
    msg::Image out;
    EXPECT_FALSE(imageFromCdr(cdr.data(), size, out)) << "size " << size << " of " << cdr.size();
  }
  for (unsigned char kind : {2, 3, 8, 9, 10, 11}) {  // PL_CDR, PL_CDR2, D_CDR2: not plain
    std::vector<unsigned char> other = cdr;
    other[1] = kind;
    msg::Image out;
    EXPECT_FALSE(imageFromCdr(other.data(), other.size(), out)) << "encoding " << int(kind);
  }
}

TEST(CycloneImageFromCdr, RefusesAStringWithoutItsTerminator) {
  msg::Image image = testing::makeSample<msg::Image>(1, 1);
  std::vector<unsigned char> cdr = cycloneCdr(image, 1);
  // The encoding string follows 4 u64 and 3 u32 fields: its length at payload offset 44.
  const std::size_t string_start = 4 + 44 + 4;
  ASSERT_EQ(cdr[string_start + image.encoding.size()], '\0');
  cdr[string_start + image.encoding.size()] = 'x';
  msg::Image out;
  EXPECT_FALSE(imageFromCdr(cdr.data(), cdr.size(), out));
}

}  // namespace
}  // namespace daisy::transport
