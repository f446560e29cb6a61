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
  bool readOctets(std::vector<std::uint8_t>& value) {
    std::uint32_t length = 0;
    if (!read(length) || size_ - position_ < length) return false;
    value.assign(data_ + position_, data_ + position_ + length);
    position_ += length;
    return true;
  }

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

bool imageFromCdr(const unsigned char* cdr, std::size_t size, msg::Image& out) {
  if (size < 4 || cdr[0] != 0) return false;
  // Encapsulation identifiers (DDS-XTypes 7.6.3.1.2): CDR_BE 0, CDR_LE 1, PLAIN_CDR2_BE 6, PLAIN_CDR2_LE 7.
  const unsigned char kind = cdr[1];
  if (kind != 0 && kind != 1 && kind != 6 && kind != 7) return false;
  constexpr bool kHostLittle = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;
  const bool little = (kind & 1) != 0;
  CdrReader in(cdr + 4, size - 4, little != kHostLittle, kind >= 6 ? 4 : 8);
  return in.read(out.camera_id) && in.read(out.vehicle_id) && in.read(out.stamp_ns) &&
         in.read(out.sequence_number) && in.read(out.width_px) && in.read(out.height_px) &&
         in.read(out.step_bytes) && in.readString(out.encoding) && in.readOctets(out.pixels);
}

}  // namespace daisy::transport
