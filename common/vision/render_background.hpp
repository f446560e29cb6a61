#pragma once
/// Background textures for the renderer: periodic, so a camera that moves shifts them without seams.

#include <opencv2/core.hpp>

#include "vision/renderer.hpp"

namespace daisy::vision {

/// A periodic BGR texture of `period_px` x `period_px` pixels (CV_8UC3), the same for the same seed.
/// kCeiling: bright glazing panels between dark roof beams, with smooth shading and fine grain.
/// kSky: a blue-white gradient with soft clouds.
cv::Mat makeBackgroundTexture(BackgroundKind kind, int period_px, unsigned seed);

/// The texture of `kind` (fixed seed) as BGR and as grey, made once per process and shared
/// (thread-safe; callers must not write into the returned images).
struct BackgroundTextures {
  cv::Mat bgr;
  cv::Mat grey;
};
const BackgroundTextures& sharedBackground(BackgroundKind kind);

/// Copies a width x height window of the periodic `texture` starting at (offset_x, offset_y),
/// wrapped at the period, into `out` (same type as texture, allocated here).
void copyPeriodicWindow(const cv::Mat& texture, int offset_x, int offset_y, int width, int height,
                        cv::Mat& out);

}  // namespace daisy::vision
