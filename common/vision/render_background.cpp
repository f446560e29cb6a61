#include "vision/render_background.hpp"

#include <algorithm>
#include <cstring>
#include <map>
#include <mutex>
#include <opencv2/imgproc.hpp>

namespace daisy::vision {
namespace {

/// Smooth periodic noise in [-1, 1]: random values on a coarse grid x grid torus, padded by two cells
/// of its own wrap-around and upscaled bicubically by an integer factor; the crop is exactly periodic.
cv::Mat periodicNoise(int period_px, int grid, cv::RNG& rng) {
  CV_Assert(period_px % grid == 0);
  const int scale = period_px / grid;
  constexpr int kPad = 2;  // bicubic reads two neighbours each side
  cv::Mat coarse(grid, grid, CV_32F);
  rng.fill(coarse, cv::RNG::UNIFORM, -1.0, 1.0);
  cv::Mat padded;
  cv::copyMakeBorder(coarse, padded, kPad, kPad, kPad, kPad, cv::BORDER_WRAP);
  cv::Mat fine;
  cv::resize(padded, fine, cv::Size(padded.cols * scale, padded.rows * scale), 0, 0, cv::INTER_CUBIC);
  return fine(cv::Rect(kPad * scale, kPad * scale, period_px, period_px)).clone();
}

}  // namespace

cv::Mat makeBackgroundTexture(BackgroundKind kind, int period_px, unsigned seed) {
  cv::RNG rng(seed);
  const cv::Mat broad = periodicNoise(period_px, 4, rng);
  const cv::Mat medium = periodicNoise(period_px, 16, rng);
  const cv::Mat grain = periodicNoise(period_px, 256, rng);
  cv::Mat texture(period_px, period_px, CV_8UC3);
  const int beam_period = period_px / 8;  // a divisor of the period keeps the texture periodic
  for (int y = 0; y < period_px; ++y) {
    auto* row = texture.ptr<cv::Vec3b>(y);
    for (int x = 0; x < period_px; ++x) {
      const float b = broad.at<float>(y, x), m = medium.at<float>(y, x), g = grain.at<float>(y, x);
      float blue = 0, green = 0, red = 0;
      if (kind == BackgroundKind::kCeiling) {
        // Glazing lit from above, dark beams along both axes, some purlins thinner than the beams.
        float level = 175.0f + 30.0f * b + 12.0f * m + 6.0f * g;
        const int bx = x % beam_period, by = y % beam_period;
        const bool beam = bx < 7 || by < 5;
        const bool purlin = std::abs(bx - beam_period / 2) < 2;
        if (beam)
          level = 70.0f + 10.0f * m + 4.0f * g;
        else if (purlin)
          level = 110.0f + 8.0f * m + 4.0f * g;
        blue = level + 6.0f;
        green = level + 2.0f;
        red = level - 4.0f;
      } else {
        // Sky: brighter toward the top of the texture, clouds where the medium noise is high.
        const float height = static_cast<float>(y) / static_cast<float>(period_px);
        const float cloud = std::clamp((0.6f * m + 0.4f * b + 0.1f) * 1.8f, 0.0f, 1.0f);
        const float sky_blue = 205.0f + 20.0f * height, sky_green = 160.0f + 25.0f * height,
                    sky_red = 110.0f + 30.0f * height;
        blue = (1 - cloud) * sky_blue + cloud * (225.0f + 10.0f * g);
        green = (1 - cloud) * sky_green + cloud * (222.0f + 10.0f * g);
        red = (1 - cloud) * sky_red + cloud * (218.0f + 10.0f * g);
      }
      row[x] = cv::Vec3b(cv::saturate_cast<uchar>(blue), cv::saturate_cast<uchar>(green),
                         cv::saturate_cast<uchar>(red));
    }
  }
  return texture;
}

const BackgroundTextures& sharedBackground(BackgroundKind kind) {
  static std::mutex mutex;
  static std::map<BackgroundKind, BackgroundTextures> cache;
  constexpr int kPeriodPx = 1024;
  constexpr unsigned kSeed = 0x5eed;
  const std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(kind);
  if (it == cache.end()) {
    BackgroundTextures textures;
    textures.bgr = makeBackgroundTexture(kind, kPeriodPx, kSeed);
    cv::cvtColor(textures.bgr, textures.grey, cv::COLOR_BGR2GRAY);
    it = cache.emplace(kind, std::move(textures)).first;
  }
  return it->second;  // std::map nodes are stable
}

void copyPeriodicWindow(const cv::Mat& texture, int offset_x, int offset_y, int width, int height,
                        cv::Mat& out) {
  CV_Assert(texture.rows == texture.cols && texture.isContinuous());
  const int period = texture.cols;
  const std::size_t pixel_bytes = texture.elemSize();
  out.create(height, width, texture.type());
  offset_x = ((offset_x % period) + period) % period;
  offset_y = ((offset_y % period) + period) % period;
  for (int y = 0; y < height; ++y) {
    const uchar* src = texture.ptr<uchar>((offset_y + y) % period);
    uchar* dst = out.ptr<uchar>(y);
    int x = 0, source_x = offset_x;
    while (x < width) {
      const int run = std::min(width - x, period - source_x);
      std::memcpy(dst + x * pixel_bytes, src + source_x * pixel_bytes, run * pixel_bytes);
      x += run;
      source_x = 0;
    }
  }
}

}  // namespace daisy::vision
