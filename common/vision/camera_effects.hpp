#pragma once
/// What a real camera does to the optical image that a plain Gaussian blur and Gaussian noise do not
/// (the renderer's realism, scenario `noise`): defocus, vignetting, uneven illumination, shot and read
/// noise, JPEG compression. Motion blur needs the camera's motion and is the renderer's
/// (Renderer::render of a scenario camera averages sub-frames over the exposure).

#include <cstdint>
#include <opencv2/core.hpp>

namespace daisy::vision {

struct CameraEffects {
  /// Exposure time (s): the renderer averages the scene over it as the camera moves (motion blur).
  double exposure_s = 0;
  /// Radius (px) of the pillbox kernel of an out-of-focus lens; 0 for none.
  double defocus_radius_px = 0;
  /// Fraction of the light lost in the image's corners, falling off with the square of the distance
  /// from the centre (a cos⁴ law's first term); 0..0.9.
  double vignetting = 0;
  /// Light that falls unevenly across the scene: a gain 1 ± this across the image, along a direction
  /// drawn from the scene's seed; 0..0.9.
  double illumination_gradient = 0;
  /// Shot noise: a pixel at grey level 255 collected this many electrons (Poisson, so its variance in
  /// grey levels is I·255/full_well); 0 for none.
  double full_well_electrons = 0;
  /// Read noise σ (grey levels), added to the shot noise.
  double read_noise = 0;
  /// JPEG compression at this quality (1..100); 0 for none.
  int jpeg_quality = 0;

  bool any() const {
    return exposure_s > 0 || defocus_radius_px > 0 || vignetting > 0 || illumination_gradient > 0 ||
           full_well_electrons > 0 || read_noise > 0 || jpeg_quality > 0;
  }
};

/// Throws std::invalid_argument naming the field when a value is out of its range.
void checkEffects(const CameraEffects& effects);

/// The optics, on the 8-bit optical image before exposure: defocus, vignetting, illumination (its
/// direction drawn from `scene_seed`, the same in every frame).
void applyOptics(cv::Mat& image, const CameraEffects& effects, std::uint64_t scene_seed);

/// Exposure (I <- gain I + offset), then shot and read noise, rounded and saturated to 8 bits. Only when
/// full_well_electrons or read_noise is set.
void applySensorNoise(cv::Mat& image, const CameraEffects& effects, double gain, double offset,
                      std::uint64_t frame_seed);

/// Encodes and decodes the image as JPEG at effects.jpeg_quality (when set).
void applyJpeg(cv::Mat& image, const CameraEffects& effects);

}  // namespace daisy::vision
