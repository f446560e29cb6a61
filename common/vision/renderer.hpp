#pragma once
/// Synthetic camera images of planar targets with exactly known corners.
///
/// Pixel convention (OpenCV's): the centre of pixel (u, v) is at coordinate (u, v); pixel (0, 0)
/// covers [-0.5, 0.5] x [-0.5, 0.5]. Every pixel is the area average of the scene over that square
/// (supersampled where an edge crosses it), so the printed edges and corners of a target are where
/// its exact projection puts them, to well under 0.05 px without blur or noise.
///
/// Image formation, in order: background texture; targets (AprilTag 36h11 bitmaps from OpenCV's
/// DICT_APRILTAG_36h11 with their white quiet zone, or coloured rectangles), seen through the lens
/// with its distortion; border occluder bands; Gaussian blur; exposure (gain, offset); Gaussian
/// per-pixel intensity noise; rounding and saturation to 8 bits.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "geometry/camera.hpp"
#include "scenario/scenario.hpp"
#include "vision/camera_effects.hpp"

namespace daisy::vision {

enum class PixelFormat { kGrey8, kBgr8 };

/// What lies behind the targets: a greenhouse roof (bright panels, dark beams, smooth shading) or a
/// sky (gradient with clouds). Never flat. It is a texture that shifts with the camera's position,
/// not a geometrically exact scene, and it carries no truth.
enum class BackgroundKind { kCeiling, kSky };

/// Bands along the image border covered by an opaque occluder (a part of the vehicle in view),
/// drawn over the targets. Widths in pixels; 0 for none.
struct BorderOcclusion {
  int left_px = 0;
  int top_px = 0;
  int right_px = 0;
  int bottom_px = 0;
  /// Grey level of the occluder (before exposure and noise).
  double level = 40.0;
};

/// Renderer parameters with their defaults.
struct RenderOptions {
  PixelFormat format = PixelFormat::kGrey8;
  BackgroundKind background = BackgroundKind::kCeiling;
  /// Gaussian per-pixel intensity noise, grey levels (independent per channel for BGR).
  double intensity_sigma = 0.0;
  /// Gaussian blur of the optical image, pixels; 0 for none.
  double blur_sigma_px = 0.0;
  /// Exposure: every intensity I becomes gain * I + offset before noise.
  double exposure_gain = 1.0;
  double exposure_offset = 0.0;
  /// Printed white and black of a tag, grey levels (before exposure).
  double white_level = 230.0;
  double black_level = 25.0;
  /// Width of the white quiet zone around an AprilTag's black square, in bit cells.
  int quiet_zone_cells = 1;
  /// Pixels crossed by an edge are the mean of supersampling^2 sub-samples on a rank-1 lattice (area
  /// anti-aliasing; axis-aligned edges resolved to 1/supersampling^2 px); 1 disables it.
  int supersampling = 4;
  BorderOcclusion occlusion;
  /// A real camera's defocus, vignetting, uneven light, shot and read noise, JPEG and motion blur
  /// (vision/camera_effects.hpp). With shot or read noise set they replace intensity_sigma's noise.
  CameraEffects effects;
  /// Seed of the noise; combined with the frame seed of each render call.
  std::uint64_t seed = 0;
};

/// Options with a scenario's noise block (intensity sigma, blur, the camera effects, seed) and the other
/// defaults.
RenderOptions renderOptionsFrom(const scenario::Noise& noise);

/// Truth for one target that was drawn in the frame.
struct RenderedTarget {
  std::size_t target_index = 0;
  std::string target_id;
  scenario::TargetFamily family = scenario::TargetFamily::kAprilTag36h11;
  /// AprilTag code, -1 for rectangles.
  int code = -1;
  scenario::Colour colour = scenario::Colour::kRed;
  /// Exact projections of the corners s_i (DESIGN.md order), distortion applied, OpenCV's pixel
  /// convention. Also given for corners outside the image.
  std::array<Eigen::Vector2d, 4> corners_px;
  /// Corner inside the image, not under an occluder band and not behind a nearer target.
  std::array<bool, 4> corner_visible{false, false, false, false};
  /// The whole target, quiet zone included, is inside the image, clear of the occluder bands and of
  /// nearer targets.
  bool fully_visible = false;
  /// Shortest side of the projected corner quadrilateral, pixels.
  double min_side_px = 0;
};

/// One rendered image and its truth.
struct RenderedFrame {
  /// CV_8UC1 (kGrey8) or CV_8UC3 (kBgr8), camera width x height.
  cv::Mat image;
  geometry::Pose T_G_C = geometry::Pose::Identity();
  /// Targets drawn (entirely in front of and facing the camera, at least partly in the image), in
  /// scenario order. Overlapping targets are drawn far to near.
  std::vector<RenderedTarget> targets;
};

/// Renders the targets of a scene for any camera. Caches the background texture, tag bitmaps,
/// noise table and undistortion maps; not thread-safe (use one Renderer per thread).
class Renderer {
 public:
  /// Throws std::invalid_argument on a target with non-positive size or an AprilTag code outside
  /// the dictionary, or options out of range (negative sigma, supersampling < 1, quiet zone < 0).
  explicit Renderer(std::vector<scenario::Target> targets, RenderOptions options = {});
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;

  /// Renders what `camera` at T_G_C sees. `frame_seed` selects the noise: the same seed gives the
  /// same image. Throws std::invalid_argument when !camera.isValid().
  RenderedFrame render(const geometry::CameraModel& camera, const geometry::Pose& T_G_C,
                       std::uint64_t frame_seed = 0);

  /// Renders a scenario camera at time t_s (T_G_C from the vehicle's trajectory); the frame seed
  /// comes from the camera id and t_s, so a replay gives the same image. With effects.exposure_s set,
  /// the scene is the mean of sub-frames over [t_s - exposure/2, t_s + exposure/2] (motion blur; one
  /// sub-frame per 0.75 px that a target's corner moves, odd, at most 9), the truth that of t_s.
  RenderedFrame render(const scenario::Vehicle& vehicle, const scenario::Camera& camera, double t_s);

  const RenderOptions& options() const;
  /// Changes options between frames (e.g. exposure); same checks as the constructor.
  void setOptions(const RenderOptions& options);
  /// Replaces the targets; same checks as the constructor.
  void setTargets(std::vector<scenario::Target> targets);
  /// Moves target `index` (one carried by a moving vehicle) to T_G_T; nothing is re-prepared.
  void setTargetPose(std::size_t index, const geometry::Pose& T_G_T);
  const std::vector<scenario::Target>& targets() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace daisy::vision
