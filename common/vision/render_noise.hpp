#pragma once
/// Fast Gaussian pixel noise and exposure for the renderer: a precomputed table of Gaussian values
/// read at a random offset for every image row, so a VGA frame costs one pass of additions.

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

namespace daisy::vision {

class NoiseTable {
 public:
  /// `sigma` in grey levels; the table is the same for the same seed.
  NoiseTable(double sigma, std::uint64_t seed);
  double sigma() const { return sigma_; }

  /// In place on an 8-bit image (any channel count): I <- saturate(round(gain * I + offset + n)),
  /// n ~ N(0, sigma^2) independent per pixel and channel (rows start at offsets drawn from
  /// `frame_seed`).
  void apply(cv::Mat& image, double gain, double offset, std::uint64_t frame_seed) const;

 private:
  double sigma_;
  /// sigma * z in 1/16 grey levels.
  std::vector<std::int16_t> table_;
};

/// The table for (sigma, seed), made once per process and shared (thread-safe).
std::shared_ptr<const NoiseTable> sharedNoiseTable(double sigma, std::uint64_t seed);

/// Exposure alone, without noise: I <- saturate(round(gain * I + offset)).
void applyExposure(cv::Mat& image, double gain, double offset);

/// splitmix64: a well-mixed 64-bit hash for seeds.
std::uint64_t mixSeed(std::uint64_t a, std::uint64_t b);

}  // namespace daisy::vision
