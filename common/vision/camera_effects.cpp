#include "vision/camera_effects.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "vision/render_noise.hpp"

namespace daisy::vision {
namespace {

constexpr std::size_t kUnitTableSize = std::size_t{1} << 20;

/// N(0, 1) values read at a random offset per row, as NoiseTable does (one table per process).
const std::vector<float>& unitNormalTable() {
  static std::once_flag once;
  static std::vector<float> table(kUnitTableSize);
  std::call_once(once, [] {
    cv::RNG rng(0x73686f74ULL);
    cv::Mat values(1, static_cast<int>(kUnitTableSize), CV_32F, table.data());
    rng.fill(values, cv::RNG::NORMAL, 0.0, 1.0);
  });
  return table;
}

void checkRange(double value, double low, double high, const char* field) {
  if (!std::isfinite(value) || value < low || value > high)
    throw std::invalid_argument(std::string("noise.") + field + " must be in " + std::to_string(low) + ".." +
                                std::to_string(high));
}

/// The gain of vignetting and uneven light per pixel (CV_32F): (1 - v r²/r²_corner)(1 + g·(x, y)/half size),
/// the light's direction drawn from the seed. Made once per image size, effects and seed: the light
/// falls on the scene the same way from frame to frame.
const cv::Mat& lightFalloff(cv::Size size, const CameraEffects& e, std::uint64_t seed) {
  thread_local struct {
    cv::Size size;
    double vignetting = -1, gradient = -1;
    std::uint64_t seed = 0;
    cv::Mat gain;
  } cache;
  if (cache.size == size && cache.vignetting == e.vignetting && cache.gradient == e.illumination_gradient &&
      cache.seed == seed)
    return cache.gain;
  std::mt19937_64 rng(mixSeed(seed, 0x6c69676874ULL));
  const double direction = std::uniform_real_distribution<double>(0, 2 * M_PI)(rng);
  const double gx = std::cos(direction) * e.illumination_gradient, gy = std::sin(direction) * e.illumination_gradient;
  const double cx = 0.5 * (size.width - 1), cy = 0.5 * (size.height - 1);
  const double r2_corner = std::max(cx * cx + cy * cy, 1.0);
  cv::Mat gain(size, CV_32F);
  for (int y = 0; y < size.height; ++y) {
    float* row = gain.ptr<float>(y);
    const double dy = y - cy;
    for (int x = 0; x < size.width; ++x) {
      const double dx = x - cx;
      row[x] = static_cast<float>((1 - e.vignetting * (dx * dx + dy * dy) / r2_corner) *
                                  (1 + gx * dx / std::max(cx, 1.0) + gy * dy / std::max(cy, 1.0)));
    }
  }
  cache = {size, e.vignetting, e.illumination_gradient, seed, gain};
  return cache.gain;
}

}  // namespace

void checkEffects(const CameraEffects& e) {
  checkRange(e.exposure_s, 0, 1, "exposure_s");
  checkRange(e.defocus_radius_px, 0, 20, "defocus_radius_px");
  checkRange(e.vignetting, 0, 0.9, "vignetting");
  checkRange(e.illumination_gradient, 0, 0.9, "illumination_gradient");
  checkRange(e.full_well_electrons, 0, 1e7, "full_well_electrons");
  checkRange(e.read_noise, 0, 100, "read_noise");
  if (e.jpeg_quality < 0 || e.jpeg_quality > 100) throw std::invalid_argument("noise.jpeg_quality must be in 0..100");
}

void applyOptics(cv::Mat& image, const CameraEffects& e, std::uint64_t scene_seed) {
  if (e.defocus_radius_px > 0) {
    // A pillbox of the radius, its edge pixels weighted by their coverage (sampled 8x8).
    const int r = static_cast<int>(std::ceil(e.defocus_radius_px));
    cv::Mat kernel(2 * r + 1, 2 * r + 1, CV_32F, cv::Scalar(0));
    for (int y = -r; y <= r; ++y)
      for (int x = -r; x <= r; ++x) {
        int inside = 0;
        for (int sy = 0; sy < 8; ++sy)
          for (int sx = 0; sx < 8; ++sx) {
            const double px = x - 0.5 + (sx + 0.5) / 8, py = y - 0.5 + (sy + 0.5) / 8;
            inside += px * px + py * py <= e.defocus_radius_px * e.defocus_radius_px;
          }
        kernel.at<float>(y + r, x + r) = static_cast<float>(inside) / 64.0f;
      }
    kernel /= cv::sum(kernel)[0];
    cv::filter2D(image, image, -1, kernel, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
  }
  if (e.vignetting > 0 || e.illumination_gradient > 0) {
    const cv::Mat& gain = lightFalloff(image.size(), e, scene_seed);
    cv::Mat scaled;
    image.convertTo(scaled, CV_32F);
    if (image.channels() == 1) {
      cv::multiply(scaled, gain, scaled);
    } else {
      cv::Mat gains;
      cv::merge(std::vector<cv::Mat>(static_cast<std::size_t>(image.channels()), gain), gains);
      cv::multiply(scaled, gains, scaled);
    }
    scaled.convertTo(image, image.type());
  }
}

void applySensorNoise(cv::Mat& image, const CameraEffects& e, double gain, double offset, std::uint64_t frame_seed) {
  CV_Assert(image.depth() == CV_8U);
  const std::vector<float>& unit = unitNormalTable();
  // σ(I) in grey levels for every exposed level I: read noise and shot noise (variance I·255/full_well).
  const double shot = e.full_well_electrons > 0 ? 255.0 / e.full_well_electrons : 0.0;
  float exposed[256], sigma[256];
  for (int v = 0; v < 256; ++v) {
    const double I = std::clamp(gain * v + offset, 0.0, 255.0);
    exposed[v] = static_cast<float>(gain * v + offset);
    sigma[v] = static_cast<float>(std::sqrt(e.read_noise * e.read_noise + shot * I));
  }
  const int row_values = image.cols * image.channels();
  CV_Assert(static_cast<std::size_t>(row_values) < kUnitTableSize);
  std::mt19937_64 rng(mixSeed(frame_seed, 0x73656e736f72ULL));
  std::uniform_int_distribution<std::size_t> start(0, kUnitTableSize - static_cast<std::size_t>(row_values));
  for (int y = 0; y < image.rows; ++y) {
    uchar* row = image.ptr<uchar>(y);
    const float* z = unit.data() + start(rng);
    for (int i = 0; i < row_values; ++i) row[i] = cv::saturate_cast<uchar>(exposed[row[i]] + sigma[row[i]] * z[i]);
  }
}

void applyDemosaicing(cv::Mat& image, const CameraEffects& e) {
  using Demosaicing = CameraEffects::Demosaicing;
  if (e.demosaicing == Demosaicing::kNone) return;
  // RGGB: red at even rows and columns, blue at odd ones; OpenCV calls this layout BayerBG.
  cv::Mat raw(image.size(), CV_8UC1);
  if (image.channels() == 1) {
    image.copyTo(raw);
  } else {
    for (int y = 0; y < image.rows; ++y) {
      const cv::Vec3b* in = image.ptr<cv::Vec3b>(y);
      uchar* out = raw.ptr<uchar>(y);
      for (int x = 0; x < image.cols; ++x) out[x] = in[x][y % 2 == 0 ? (x % 2 == 0 ? 2 : 1) : (x % 2 == 0 ? 1 : 0)];
    }
  }
  const int code = e.demosaicing == Demosaicing::kBilinear ? cv::COLOR_BayerBG2BGR : cv::COLOR_BayerBG2BGR_EA;
  cv::Mat bgr;
  cv::demosaicing(raw, bgr, code);
  if (image.channels() == 1)
    cv::cvtColor(bgr, image, cv::COLOR_BGR2GRAY);
  else
    image = bgr;
}

void applyJpeg(cv::Mat& image, const CameraEffects& e) {
  if (e.jpeg_quality <= 0) return;
  std::vector<uchar> bytes;
  if (!cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, e.jpeg_quality}))
    throw std::runtime_error("JPEG encoding failed");
  image = cv::imdecode(bytes, image.channels() == 1 ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
}

}  // namespace daisy::vision
