// daisy's Cyclone Image type, through its serdata operations as Cyclone calls them (no domain):
// the wire form is Cyclone's own, received fragments of any size and overlap assemble to the image,
// references into a written image are exact, and the pixels move out only to a sole owner.

#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>
#include <dds/ddsi/q_radmin.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "cyclone_cdr.hpp"
#include "test_samples.hpp"
#include "transport/cyclonedds/cyclonedds_image_type.hpp"
#include "transport/image_cdr.hpp"

namespace daisy::transport {
namespace {

using cyclonedds::imageFromSerdata;
using cyclonedds::imageSerdata;

struct TypeDeleter {
  void operator()(ddsi_sertype* type) const { ddsi_sertype_free(type); }
};
struct SerdataUnref {
  void operator()(ddsi_serdata* d) const { ddsi_serdata_unref(d); }
};
using TypePtr = std::unique_ptr<ddsi_sertype, TypeDeleter>;
using SerdataPtr = std::unique_ptr<ddsi_serdata, SerdataUnref>;

msg::Image bigImage(std::size_t bytes) {
  msg::Image image = testing::makeSample<msg::Image>(3, 4);
  image.width_px = static_cast<std::uint32_t>(bytes);
  image.height_px = 1;
  image.step_bytes = static_cast<std::uint32_t>(bytes);
  image.encoding = "mono8";
  image.pixels.resize(bytes);
  for (std::size_t i = 0; i < bytes; ++i) image.pixels[i] = static_cast<std::uint8_t>(i * 31 + i / 251);
  return image;
}

std::vector<unsigned char> serialized(const ddsi_serdata* d) {
  std::vector<unsigned char> out(ddsi_serdata_size(d));
  ddsi_serdata_to_ser(d, 0, out.size(), out.data());
  return out;
}

/// Received fragments as Cyclone hands them to from_ser: one rmsg per fragment, bytes
/// [starts[i], starts[i] + length) of `cdr` (the last one to the end).
class FragmentChain {
 public:
  FragmentChain(const std::vector<unsigned char>& cdr, const std::vector<std::size_t>& starts, std::size_t length) {
    for (std::size_t i = 0; i < starts.size(); ++i) {
      const std::size_t min = starts[i];
      const std::size_t maxp1 = i + 1 == starts.size() ? cdr.size() : std::min(cdr.size(), min + length);
      auto* rmsg = static_cast<nn_rmsg*>(std::calloc(1, sizeof(nn_rmsg) + (maxp1 - min)));
      std::memcpy(NN_RMSG_PAYLOAD(rmsg), cdr.data() + min, maxp1 - min);
      rmsgs_.push_back(rmsg);
      auto rdata = std::make_unique<nn_rdata>();
      *rdata = nn_rdata{};
      rdata->rmsg = rmsg;
      rdata->min = static_cast<uint32_t>(min);
      rdata->maxp1 = static_cast<uint32_t>(maxp1);
      rdata->payload_zoff = 0;
      if (!rdatas_.empty()) rdatas_.back()->nextfrag = rdata.get();
      rdatas_.push_back(std::move(rdata));
    }
  }
  ~FragmentChain() {
    for (nn_rmsg* m : rmsgs_) std::free(m);
  }
  const nn_rdata* head() const { return rdatas_.front().get(); }

 private:
  std::vector<nn_rmsg*> rmsgs_;
  std::vector<std::unique_ptr<nn_rdata>> rdatas_;
};

/// Fragments of `size` bytes each, starting every `step` bytes (step < size: overlapping).
std::vector<std::size_t> starts(std::size_t total, std::size_t step) {
  std::vector<std::size_t> out;
  for (std::size_t at = 0; at < total; at += step) out.push_back(at);
  return out;
}

TEST(CycloneImageType, WritesWhatCycloneWrites) {
  TypePtr type(cyclonedds::newImageType());
  for (const std::size_t bytes : {0u, 1u, 3u, 120u, 307200u}) {
    const msg::Image image = bigImage(bytes);
    SerdataPtr d(imageSerdata(type.get(), msg::Image(image)));
    ASSERT_NE(d, nullptr);
    const std::vector<unsigned char> ours = serialized(d.get());
    const std::vector<unsigned char> cyclone = cycloneCdr(image, 1);  // payload without padding
    // Padded with zeros to a multiple of 4, the options saying how many, as Cyclone's writer does.
    ASSERT_EQ(ours.size(), (cyclone.size() + 3) / 4 * 4) << bytes << " pixel bytes";
    EXPECT_EQ(ours[0], 0);
    EXPECT_EQ(ours[1], 1);
    EXPECT_EQ(ours[2], 0);
    EXPECT_EQ(ours[3], ours.size() - cyclone.size());
    EXPECT_TRUE(std::equal(cyclone.begin() + 4, cyclone.end(), ours.begin() + 4)) << bytes << " pixel bytes";
    EXPECT_TRUE(std::all_of(ours.begin() + static_cast<std::ptrdiff_t>(cyclone.size()), ours.end(),
                            [](unsigned char b) { return b == 0; }));
  }
}

TEST(CycloneImageType, ReadsFragmentsOfEverySizeAndOverlap) {
  TypePtr type(cyclonedds::newImageType());
  const msg::Image image = bigImage(5000);
  for (unsigned char kind : {0, 1, 6, 7}) {
    const std::vector<unsigned char> cdr = cycloneCdr(image, kind);
    // One piece; 1-byte pieces (the header split everywhere); Cyclone- and Fast-DDS-like sizes;
    // overlapping fragments.
    for (const auto& [step, length] : std::vector<std::pair<std::size_t, std::size_t>>{
             {cdr.size(), cdr.size()}, {1, 1}, {7, 7}, {64, 64}, {1000, 1000}, {900, 1000}, {13, 40}}) {
      FragmentChain chain(cdr, starts(cdr.size(), step), length);
      SerdataPtr d(ddsi_serdata_from_ser(type.get(), SDK_DATA, chain.head(), cdr.size()));
      ASSERT_NE(d, nullptr) << "encoding " << int(kind) << " step " << step << " length " << length;
      msg::Image back;
      ASSERT_TRUE(imageFromSerdata(d.get(), back));
      EXPECT_EQ(back, image) << "encoding " << int(kind) << " step " << step << " length " << length;
    }
  }
}

TEST(CycloneImageType, RefusesTruncatedOrForeignData) {
  TypePtr type(cyclonedds::newImageType());
  std::vector<unsigned char> cdr = cycloneCdr(bigImage(300), 1);
  for (const std::size_t size : {std::size_t{4}, std::size_t{40}, cdr.size() - 1}) {
    FragmentChain chain(cdr, {0}, size);
    EXPECT_EQ(ddsi_serdata_from_ser(type.get(), SDK_DATA, chain.head(), size), nullptr) << "size " << size;
  }
  {
    // A pixel count far beyond the announced size (garbage from the network) is refused before
    // anything that large is allocated.
    std::vector<unsigned char> huge = cdr;
    msg::Image fields;
    ImageCdrPixels pixels;
    ASSERT_TRUE(imageFieldsFromCdr(huge.data(), huge.size(), fields, pixels));
    const std::uint32_t count = 0xFFFFFFF0u;
    std::memcpy(huge.data() + pixels.offset - 4, &count, 4);
    FragmentChain chain(huge, {0}, huge.size());
    EXPECT_EQ(ddsi_serdata_from_ser(type.get(), SDK_DATA, chain.head(), huge.size()), nullptr);
  }
  cdr[1] = 2;  // PL_CDR: not a plain encoding
  FragmentChain chain(cdr, {0}, cdr.size());
  EXPECT_EQ(ddsi_serdata_from_ser(type.get(), SDK_DATA, chain.head(), cdr.size()), nullptr);
}

TEST(CycloneImageType, ReferencesEveryRangeExactly) {
  TypePtr type(cyclonedds::newImageType());
  const msg::Image image = bigImage(200003);  // head + pixels not a multiple of 4: padding at the end
  SerdataPtr d(imageSerdata(type.get(), msg::Image(image)));
  const std::vector<unsigned char> whole = serialized(d.get());
  const std::size_t padded = whole.size();
  ASSERT_EQ(padded % 4, 0u);
  for (const std::size_t fragment : {std::size_t{62000}, std::size_t{1024}, padded}) {
    for (std::size_t off = 0; off < padded; off += fragment) {
      const std::size_t sz = std::min(fragment, padded - off);
      ddsrt_iovec_t ref{};
      ddsi_serdata* held = ddsi_serdata_to_ser_ref(d.get(), off, sz, &ref);
      ASSERT_EQ(ref.iov_len, sz);
      const auto* bytes = static_cast<const unsigned char*>(ref.iov_base);
      for (std::size_t i = 0; i < sz; ++i) {
        ASSERT_EQ(bytes[i], whole[off + i]) << "offset " << off + i << " fragment " << fragment;
      }
      ddsi_serdata_to_ser_unref(held, &ref);
    }
  }
}

TEST(CycloneImageType, PixelsMoveUnlessMoreThanTheDeliveryHoldsTheSample) {
  TypePtr type(cyclonedds::newImageType());
  const msg::Image image = bigImage(1000);
  SerdataPtr d(imageSerdata(type.get(), msg::Image(image)));
  ddsi_serdata* delivery = ddsi_serdata_ref(d.get());
  ddsi_serdata* third = ddsi_serdata_ref(d.get());
  for (int i = 0; i < 2; ++i) {  // three holders: copied, so the second take sees the pixels too
    msg::Image copy;
    ASSERT_TRUE(imageFromSerdata(d.get(), copy));
    EXPECT_EQ(copy, image);
  }
  ddsi_serdata_unref(third);
  msg::Image moved;
  ASSERT_TRUE(imageFromSerdata(d.get(), moved));  // the taker and the delivery: moved
  EXPECT_EQ(moved, image);
  msg::Image after;
  ASSERT_TRUE(imageFromSerdata(d.get(), after));
  EXPECT_TRUE(after.pixels.empty());
  ddsi_serdata_unref(delivery);
}

TEST(CycloneImageType, EveryTypeObjectIsItsOwn) {
  // Cyclone makes one serdata of a sample per reader type: types of their own keep readers from
  // sharing one whose pixels a taker moves.
  TypePtr a(cyclonedds::newImageType());
  TypePtr b(cyclonedds::newImageType());
  EXPECT_TRUE(a->ops->equal(a.get(), a.get()));
  EXPECT_FALSE(a->ops->equal(a.get(), b.get()));
}

TEST(CycloneImageType, ConvertsTheGeneratedCSample) {
  TypePtr type(cyclonedds::newImageType());
  const msg::Image image = bigImage(77);
  daisy_Image c{};
  cyclonedds::CycloneScratch scratch;
  cyclonedds::toCyclone(image, c, scratch);
  SerdataPtr d(ddsi_serdata_from_sample(type.get(), SDK_DATA, &c));
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(serialized(d.get()), serialized(SerdataPtr(imageSerdata(type.get(), msg::Image(image))).get()));
  daisy_Image out{};
  ASSERT_TRUE(ddsi_serdata_to_sample(d.get(), &out, nullptr, nullptr));
  msg::Image back;
  cyclonedds::fromCyclone(out, back);
  EXPECT_EQ(back, image);
  dds_sample_free(&out, &daisy_Image_desc, DDS_FREE_CONTENTS);
}

}  // namespace
}  // namespace daisy::transport
