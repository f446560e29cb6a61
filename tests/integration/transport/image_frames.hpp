#pragma once
// The frames of the large-image tests: every byte of row r of frame s is (s + r) mod 251, so a
// frame mixed from two others, shifted or cut short is caught.

#include <cstdint>
#include <cstring>
#include <set>

#include "test_samples.hpp"
#include "transport/messages.hpp"

namespace daisy::transport::testing {

inline constexpr const char* kImageTopic = "daisy/test/images";

inline void fillFrame(msg::Image& image, std::uint64_t seq, std::uint32_t width, std::uint32_t height) {
  image.camera_id = 1;
  image.vehicle_id = 2;
  image.stamp_ns = kStampBase + static_cast<std::int64_t>(seq);
  image.sequence_number = seq;
  image.width_px = width;
  image.height_px = height;
  image.step_bytes = width * 3;
  image.encoding = "rgb8";
  image.pixels.resize(std::size_t{image.step_bytes} * height);
  for (std::uint32_t row = 0; row < height; ++row) {
    std::memset(image.pixels.data() + std::size_t{row} * image.step_bytes, static_cast<int>((seq + row) % 251),
                image.step_bytes);
  }
}

inline bool frameIsIntact(const msg::Image& image, std::uint32_t width, std::uint32_t height) {
  if (image.width_px != width || image.height_px != height || image.pixels.size() != std::size_t{width} * height * 3) {
    return false;
  }
  const std::uint64_t seq = image.sequence_number;
  for (std::uint32_t row = 0; row < height; ++row) {
    const std::uint8_t* p = image.pixels.data() + std::size_t{row} * image.step_bytes;
    const auto expected = static_cast<std::uint8_t>((seq + row) % 251);
    if (p[0] != expected || p[image.step_bytes - 1] != expected || p[image.step_bytes / 2] != expected) return false;
  }
  return true;
}

/// What one reader of a frame stream received: the sequence numbers of intact frames, and how many
/// were damaged.
struct FrameTally {
  std::set<std::uint64_t> intact;
  std::uint64_t corrupt = 0;
  void record(const msg::Image& image, std::uint32_t width, std::uint32_t height) {
    if (frameIsIntact(image, width, height)) {
      intact.insert(image.sequence_number);
    } else {
      ++corrupt;
    }
  }
};

}  // namespace daisy::transport::testing
