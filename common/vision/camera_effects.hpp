#pragma once
/// What a real camera does to the optical image that a plain Gaussian blur and Gaussian noise do not
/// (the renderer's realism, scenario `noise`): defocus, vignetting, uneven illumination, shot and read
/// noise, a colour sensor's demosaicing, JPEG compression. Motion blur needs the camera's motion and is
/// the renderer's (Renderer::render of a scenario camera averages sub-frames over the exposure).

#include <cstdint>
#include <opencv2/core.hpp>

#include "scenario/scenario.hpp"

namespace daisy::vision {

/// The effects' fields are the scenario's (scenario::CameraEffects, `noise` in a scenario file).
using scenario::CameraEffects;

/// Throws std::invalid_argument naming the field when a value is out of its range.
void checkEffects(const CameraEffects& effects);

/// The optics, on the 8-bit optical image before exposure: defocus, vignetting, illumination (its
/// direction drawn from `scene_seed`, the same in every frame).
void applyOptics(cv::Mat& image, const CameraEffects& effects, std::uint64_t scene_seed);

/// Exposure (I <- gain I + offset), then shot and read noise, rounded and saturated to 8 bits. Only when
/// full_well_electrons or read_noise is set.
void applySensorNoise(cv::Mat& image, const CameraEffects& effects, double gain, double offset,
                      std::uint64_t frame_seed);

/// A Bayer colour sensor (RGGB): each pixel keeps one colour of the image (grey: its level), then the
/// other two are interpolated back (effects.demosaicing, OpenCV's cv::demosaicing); a grey image is
/// grey again afterwards (cv::COLOR_BGR2GRAY). Nothing when effects.demosaicing is kNone.
void applyDemosaicing(cv::Mat& image, const CameraEffects& effects);

/// Encodes and decodes the image as JPEG at effects.jpeg_quality (when set).
void applyJpeg(cv::Mat& image, const CameraEffects& effects);

}  // namespace daisy::vision
