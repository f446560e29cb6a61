#pragma once
/// An Image read straight from its serialized form, for both backends' readers: one copy of the
/// pixels, into the plain message (a vendor type in between would cost a second copy, and Fast-CDR's
/// vector resize a zero fill before it).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "transport/messages.hpp"
#include "transport/pixel_buffer_pool.hpp"

namespace daisy::transport {

/// `cdr`: the 4-byte encapsulation header, then the payload. Plain XCDR1 and XCDR2, either byte
/// order; false (nothing promised about `out`) for any other encoding or a buffer that ends early:
/// the caller then falls back to the vendor's own deserializer. With a `pool`, the pixels go into
/// a spare buffer of it where one is large enough.
bool imageFromCdr(const unsigned char* cdr, std::size_t size, msg::Image& out, PixelBufferPool* pool = nullptr);

/// Where the pixel bytes of a serialized Image are: they are its last member.
struct ImageCdrPixels {
  std::size_t offset = 0;    ///< from the start of the encapsulation header
  std::uint32_t count = 0;   ///< bytes
};

/// imageFromCdr without the pixels: reads every other field from `cdr`, which need only reach the
/// first pixel byte; false as imageFromCdr for other encodings or bytes that end before it.
bool imageFieldsFromCdr(const unsigned char* cdr, std::size_t size, msg::Image& out, ImageCdrPixels& pixels);

/// The serialized form (XCDR1 little endian, encapsulation header included) of every field of
/// `image` before its pixel bytes, ending with their count: the pixel bytes follow it directly.
/// The header's options hold the number of zero bytes that must follow the pixels to make the
/// serialized size a multiple of 4, as Cyclone's writer pads it.
std::vector<unsigned char> imageCdrHead(const msg::Image& image);

}  // namespace daisy::transport
