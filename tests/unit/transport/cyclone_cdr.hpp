#pragma once
// An Image as Cyclone's own CDR writer serializes it: the reference the Image decoders and daisy's
// Cyclone Image type are checked against.

#include <dds/ddsi/ddsi_cdrstream.h>

#include <vector>

#include "transport/cyclonedds/cyclonedds_convert.hpp"

namespace daisy::transport {

/// An Image serialized by Cyclone's own CDR writer, behind the encapsulation header of `kind`
/// (0 CDR_BE, 1 CDR_LE, 6 PLAIN_CDR2_BE, 7 PLAIN_CDR2_LE).
inline std::vector<unsigned char> cycloneCdr(const msg::Image& image, unsigned char kind) {
  daisy_Image c{};
  cyclonedds::CycloneScratch scratch;
  cyclonedds::toCyclone(image, c, scratch);
  const uint32_t xcdr = kind >= 6 ? 2 : 1;
  const char* data = reinterpret_cast<const char*>(&c);
  std::vector<unsigned char> out = {0, kind, 0, 0};
  dds_ostream_t os;
  if ((kind & 1) != 0) {
    dds_ostreamLE_t le;
    dds_ostreamLE_init(&le, 0, xcdr);
    dds_stream_writeLE(&le, data, daisy_Image_desc.m_ops);
    os = le.x;
  } else {
    dds_ostreamBE_t be;
    dds_ostreamBE_init(&be, 0, xcdr);
    dds_stream_writeBE(&be, data, daisy_Image_desc.m_ops);
    os = be.x;
  }
  out.insert(out.end(), os.m_buffer, os.m_buffer + os.m_index);
  dds_ostream_fini(&os);
  return out;
}

}  // namespace daisy::transport
