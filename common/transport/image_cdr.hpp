#pragma once
/// An Image read straight from its serialized form, for both backends' readers: one copy of the
/// pixels, into the plain message (a vendor type in between would cost a second copy, and Fast-CDR's
/// vector resize a zero fill before it).

#include <cstddef>

#include "transport/messages.hpp"

namespace daisy::transport {

/// `cdr`: the 4-byte encapsulation header, then the payload. Plain XCDR1 and XCDR2, either byte
/// order; false (nothing promised about `out`) for any other encoding or a buffer that ends early:
/// the caller then falls back to the vendor's own deserializer.
bool imageFromCdr(const unsigned char* cdr, std::size_t size, msg::Image& out);

}  // namespace daisy::transport
