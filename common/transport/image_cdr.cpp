#include "transport/image_cdr.hpp"

#include <algorithm>
#include <cstring>
#include <iterator>
#include <string>
#include <vector>

namespace daisy::transport {
namespace {

/// Reads CDR primitives from a payload: alignment relative to its start (capped at 4 in XCDR2).
class CdrReader {
 public:
  CdrReader(const unsigned char* data, std::size_t size, bool swap, std::size_t max_alignment)
      : data_(data), size_(size), swap_(swap), max_alignment_(max_alignment) {}

  template <class U>
  bool read(U& value) {
    if (!align(std::min(sizeof(U), max_alignment_)) || size_ - position_ < sizeof(U)) return false;
    unsigned char bytes[sizeof(U)];
    std::memcpy(bytes, data_ + position_, sizeof(U));
    if (swap_) std::reverse(std::begin(bytes), std::end(bytes));
    std::memcpy(&value, bytes, sizeof(U));
    position_ += sizeof(U);
    return true;
  }
  /// A CDR string: length with its terminating NUL, the characters, the NUL.
  bool readString(std::string& value) {
    std::uint32_t length = 0;
    if (!read(length) || length == 0 || size_ - position_ < length || data_[position_ + length - 1] != '\0') return false;
    value.assign(reinterpret_cast<const char*>(data_ + position_), length - 1);
    position_ += length;
    return true;
  }
  std::size_t position() const { return position_; }

 private:
  bool align(std::size_t alignment) {
    const std::size_t aligned = (position_ + alignment - 1) / alignment * alignment;
    if (aligned > size_) return false;
    position_ = aligned;
    return true;
  }
  const unsigned char* data_;
  std::size_t size_;
  std::size_t position_ = 0;
  bool swap_;
  std::size_t max_alignment_;
};

}  // namespace

bool imageFieldsFromCdr(const unsigned char* cdr, std::size_t size, msg::Image& out, ImageCdrPixels& pixels) {
  if (size < 4 || cdr[0] != 0) return false;
  // Encapsulation identifiers (DDS-XTypes 7.6.3.1.2): CDR_BE 0, CDR_LE 1, PLAIN_CDR2_BE 6, PLAIN_CDR2_LE 7.
  const unsigned char kind = cdr[1];
  if (kind != 0 && kind != 1 && kind != 6 && kind != 7) return false;
  constexpr bool kHostLittle = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;
  const bool little = (kind & 1) != 0;
  CdrReader in(cdr + 4, size - 4, little != kHostLittle, kind >= 6 ? 4 : 8);
  if (!(in.read(out.camera_id) && in.read(out.vehicle_id) && in.read(out.stamp_ns) &&
        in.read(out.sequence_number) && in.read(out.width_px) && in.read(out.height_px) &&
        in.read(out.step_bytes) && in.readString(out.encoding) && in.read(pixels.count))) {
    return false;
  }
  pixels.offset = 4 + in.position();
  return true;
}

bool imageFromCdr(const unsigned char* cdr, std::size_t size, msg::Image& out, PixelBufferPool* pool) {
  ImageCdrPixels pixels;
  if (!imageFieldsFromCdr(cdr, size, out, pixels) || size - pixels.offset < pixels.count) return false;
  if (pool != nullptr) out.pixels = pool->take(pixels.count);
  out.pixels.assign(cdr + pixels.offset, cdr + pixels.offset + pixels.count);
  return true;
}

std::vector<unsigned char> imageCdrHead(const msg::Image& image) {
  static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "imageCdrHead writes the host's byte order as CDR_LE");
  std::vector<unsigned char> head = {0, 1, 0, 0};  // CDR_LE; options set below
  auto put = [&head](const auto& value) {
    const std::size_t alignment = sizeof(value);  // XCDR1: natural alignment from the payload start
    while ((head.size() - 4) % alignment != 0) head.push_back(0);
    const auto* bytes = reinterpret_cast<const unsigned char*>(&value);
    head.insert(head.end(), bytes, bytes + sizeof(value));
  };
  put(image.camera_id);
  put(image.vehicle_id);
  put(image.stamp_ns);
  put(image.sequence_number);
  put(image.width_px);
  put(image.height_px);
  put(image.step_bytes);
  put(static_cast<std::uint32_t>(image.encoding.size() + 1));
  head.insert(head.end(), image.encoding.begin(), image.encoding.end());
  head.push_back(0);
  put(static_cast<std::uint32_t>(image.pixels.size()));
  // Options (big endian): the number of padding bytes after the payload (XTypes 1.3 7.6.3.1.2).
  head[3] = static_cast<unsigned char>((4 - (head.size() + image.pixels.size()) % 4) % 4);
  return head;
}

}  // namespace daisy::transport
