#include "vision/render_noise.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <random>

namespace daisy::vision {
namespace {

constexpr std::size_t kTableSize = std::size_t{1} << 21;
constexpr int kFixedPointShift = 4;  // 1/16 grey level
constexpr int kFixedPointOne = 1 << kFixedPointShift;

}  // namespace

std::uint64_t mixSeed(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a + 0x9e3779b97f4a7c15ULL * (b + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

NoiseTable::NoiseTable(double sigma, std::uint64_t seed) : sigma_(sigma), table_(kTableSize) {
  // OpenCV's generator (Ziggurat) fills the table quickly even in a debug build of this file.
  cv::RNG rng(mixSeed(seed, 0x6e6f697365ULL));
  cv::Mat values(1, static_cast<int>(kTableSize), CV_32F);
  rng.fill(values, cv::RNG::NORMAL, 0.0, sigma * kFixedPointOne);
  cv::Mat table(1, static_cast<int>(kTableSize), CV_16S, table_.data());
  values.convertTo(table, CV_16S);                        // rounds and saturates
  CV_Assert(table.ptr<std::int16_t>() == table_.data());  // written in place
}

void NoiseTable::apply(cv::Mat& image, double gain, double offset, std::uint64_t frame_seed) const {
  CV_Assert(image.depth() == CV_8U);
  // Exposure in fixed point with the rounding half added once.
  std::int32_t lut[256];
  for (int v = 0; v < 256; ++v)
    lut[v] =
        static_cast<std::int32_t>(std::lround((gain * v + offset) * kFixedPointOne)) + kFixedPointOne / 2;
  const bool identity_exposure = gain == 1.0 && offset == 0.0;
  const int row_values = image.cols * image.channels();
  CV_Assert(static_cast<std::size_t>(row_values) < kTableSize);
  std::mt19937_64 rng(frame_seed);
  std::uniform_int_distribution<std::size_t> start(0, kTableSize - static_cast<std::size_t>(row_values));
  for (int y = 0; y < image.rows; ++y) {
    uchar* row = image.ptr<uchar>(y);
    const std::int16_t* noise = table_.data() + start(rng);
    if (identity_exposure) {
      for (int i = 0; i < row_values; ++i) {
        const std::int32_t v =
            ((row[i] << kFixedPointShift) + kFixedPointOne / 2 + noise[i]) >> kFixedPointShift;
        row[i] = static_cast<uchar>(std::clamp(v, 0, 255));
      }
    } else {
      for (int i = 0; i < row_values; ++i) {
        const std::int32_t v = (lut[row[i]] + noise[i]) >> kFixedPointShift;
        row[i] = static_cast<uchar>(std::clamp(v, 0, 255));
      }
    }
  }
}

std::shared_ptr<const NoiseTable> sharedNoiseTable(double sigma, std::uint64_t seed) {
  static std::mutex mutex;
  static std::map<std::pair<double, std::uint64_t>, std::shared_ptr<const NoiseTable>> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  auto& table = cache[{sigma, seed}];
  if (!table) table = std::make_shared<const NoiseTable>(sigma, seed);
  return table;
}

void applyExposure(cv::Mat& image, double gain, double offset) {
  if (gain == 1.0 && offset == 0.0) return;
  image.convertTo(image, image.type(), gain, offset);
}

}  // namespace daisy::vision
