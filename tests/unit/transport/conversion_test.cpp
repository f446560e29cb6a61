// Round trips of every message type through each vendor's generated type: plain -> vendor -> plain
// must give back the same message, field by field. Fast DDS goes through real CDR bytes.

#include <gtest/gtest.h>

#include <memory>

#include "test_samples.hpp"

#ifdef DAISY_HAVE_FASTDDS
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>

#include "transport/fastdds/fastdds_convert.hpp"
#endif

namespace daisy::transport {
namespace {

using testing::makeSample;

template <class T>
class Conversion : public ::testing::Test {};

using AllMessages = ::testing::Types<msg::Image, msg::CameraInfo, msg::FrameFeatures, msg::HomographyEstimate,
                                     msg::VehiclePose, msg::Odometry, msg::TargetEstimate, msg::UavHomography, msg::UavError, msg::VelocityCommand, msg::SimTruth,
                                     msg::Heartbeat>;
TYPED_TEST_SUITE(Conversion, AllMessages);

TYPED_TEST(Conversion, SamplesDifferByKeyAndRevision) {
  // Guards the round trips below against a factory that returns the same message every time.
  EXPECT_NE(makeSample<TypeParam>(1, 1), makeSample<TypeParam>(2, 1));
  EXPECT_NE(makeSample<TypeParam>(1, 1), makeSample<TypeParam>(1, 2));
}

#ifdef DAISY_HAVE_FASTDDS
TYPED_TEST(Conversion, FastDdsRoundTripThroughCdrIsExact) {
  using Fast = typename fastdds::FastTypes<TypeParam>::Type;
  for (std::uint64_t key : {0ULL, 3ULL, 0xFFFFFFFFULL}) {
    const TypeParam original = makeSample<TypeParam>(key, 7);
    Fast fast;
    fastdds::toFast(original, fast);

    std::vector<char> bytes(Fast::getCdrSerializedSize(fast) + 64);
    eprosima::fastcdr::FastBuffer out_buffer(bytes.data(), bytes.size());
    eprosima::fastcdr::Cdr writer(out_buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                                  eprosima::fastcdr::Cdr::DDS_CDR);
    writer.serialize_encapsulation();
    fast.serialize(writer);

    eprosima::fastcdr::FastBuffer in_buffer(bytes.data(), writer.getSerializedDataLength());
    eprosima::fastcdr::Cdr reader(in_buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                                  eprosima::fastcdr::Cdr::DDS_CDR);
    reader.read_encapsulation();
    Fast decoded;
    decoded.deserialize(reader);

    TypeParam back;
    fastdds::fromFast(decoded, back);
    EXPECT_EQ(back, original) << "key " << key;
  }
}

/// `image` as the generated Image type serializes it; null if that failed.
std::unique_ptr<eprosima::fastrtps::rtps::SerializedPayload_t> serializedByGeneratedType(const msg::Image& image) {
  ::daisy::Image fast;
  fastdds::toFast(image, fast);
  ::daisy::ImagePubSubType generated;
  auto payload = std::make_unique<eprosima::fastrtps::rtps::SerializedPayload_t>(generated.getSerializedSizeProvider(&fast)());
  if (!generated.serialize(&fast, payload.get())) return nullptr;
  return payload;
}

TEST(FastDdsConversion, ImageTopicTypeReadsWhatTheGeneratedTypeWrites) {
  const msg::Image original = makeSample<msg::Image>(4, 9);
  const auto serialized = serializedByGeneratedType(original);
  ASSERT_TRUE(serialized);
  eprosima::fastrtps::rtps::SerializedPayload_t& payload = *serialized;

  fastdds::ImageTopicType ours(std::make_shared<PixelBufferPool>());
  ::daisy::Image decoded;
  ASSERT_TRUE(ours.deserialize(&payload, &decoded));
  msg::Image back;
  fastdds::fromFast(decoded, back);
  EXPECT_EQ(back, original);

  payload.length = 20;  // ends inside the header fields: imageFromCdr refuses, Fast-CDR's reader refuses too
  ::daisy::Image truncated;
  EXPECT_FALSE(ours.deserialize(&payload, &truncated));
}

TEST(FastDdsConversion, ImageTopicTypeDecodesIntoASpareBufferOfThePool) {
  const msg::Image original = makeSample<msg::Image>(2, 3);
  const auto serialized = serializedByGeneratedType(original);
  ASSERT_TRUE(serialized);
  eprosima::fastrtps::rtps::SerializedPayload_t& payload = *serialized;

  auto pool = std::make_shared<PixelBufferPool>();
  std::vector<unsigned char> spare(original.pixels.size(), 0xee);
  const unsigned char* spare_data = spare.data();
  pool->give(std::move(spare));
  fastdds::ImageTopicType ours(pool);
  ::daisy::Image decoded;
  ASSERT_TRUE(ours.deserialize(&payload, &decoded));
  EXPECT_EQ(decoded.pixels().data(), spare_data);
  EXPECT_EQ(pool->size(), 0u);
  msg::Image back;
  fastdds::fromFast(decoded, back);
  EXPECT_EQ(back, original);

  // Without a spare large enough, a fresh buffer; the small spare stays.
  pool->give(std::vector<unsigned char>(original.pixels.size() - 1));
  ::daisy::Image again;
  ASSERT_TRUE(ours.deserialize(&payload, &again));
  EXPECT_EQ(pool->size(), 1u);
  fastdds::fromFast(again, back);
  EXPECT_EQ(back, original);
}

TEST(FastDdsConversion, MovingWriteHandsPixelsOverWithoutCopy) {
  msg::Image image = makeSample<msg::Image>(1, 1);
  const std::uint8_t* data = image.pixels.data();
  ::daisy::Image fast;
  fastdds::toFast(std::move(image), fast);
  EXPECT_EQ(fast.pixels().data(), data);
  msg::Image back;
  fastdds::fromFast(fast, back);
  EXPECT_EQ(back.pixels.data(), data);
}
#endif

}  // namespace
}  // namespace daisy::transport
