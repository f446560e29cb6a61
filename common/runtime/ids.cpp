#include "runtime/ids.hpp"

namespace daisy::runtime {

std::uint64_t stableId(std::string_view name) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (const unsigned char c : name) {
    hash ^= c;
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

std::uint64_t targetKey(std::string_view family, std::uint32_t code) {
  std::uint64_t high = 0;
  if (family == kAprilTagFamily) {
    high = 1;
  } else if (family == kColourFamily) {
    high = 2;
  } else {
    high = (stableId(family) & 0xffffffffULL) | 0x80000000ULL;  // never 1 or 2
  }
  return (high << 32) | code;
}

}  // namespace daisy::runtime
