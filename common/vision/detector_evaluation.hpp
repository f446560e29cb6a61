#pragma once
/// Random target layouts for rendered test scenes, and scoring of detections against the renderer's
/// truth: detection rate, false detections, corner errors. Used by the detector tests and benchmarks.

#include <cstdint>
#include <random>
#include <vector>

#include "geometry/camera.hpp"
#include "scenario/scenario.hpp"
#include "vision/detector.hpp"
#include "vision/renderer.hpp"

namespace daisy::vision {

/// How randomTargetLayout places targets in front of a camera at T_G_C = identity.
struct TargetLayoutParams {
  int count = 4;
  scenario::TargetFamily family = scenario::TargetFamily::kAprilTag36h11;
  /// Range of the shortest projected side of each target [px].
  double min_side_px = 30;
  double max_side_px = 120;
  /// Largest tilt of a target's normal away from the optical axis [rad].
  double max_tilt_rad = 0.7;
  /// Side of an AprilTag's black square, or a rectangle's width [m]; a rectangle's height is half of it
  /// (the greenhouse paper's 300 mm x 150 mm).
  double size_m = 0.2;
  /// Free margin kept around each target (beyond its quiet zone) and to the image border [px].
  double margin_px = 6;
};

/// `params.count` targets (distinct AprilTag codes, or distinct colours for rectangles), each fully
/// inside the image of `camera` at T_G_C = identity with its shortest side in the requested range,
/// tilted and turned at random, not overlapping. Fewer when they do not fit after many tries.
std::vector<scenario::Target> randomTargetLayout(const geometry::CameraModel& camera,
                                                 const TargetLayoutParams& params, std::mt19937_64& rng);

/// `frames` frames, each a new random layout (randomTargetLayout) rendered with `options` by `camera`
/// at T_G_C = identity; the same seed gives the same frames.
std::vector<RenderedFrame> renderRandomFrames(const geometry::CameraModel& camera, const TargetLayoutParams& layout,
                                              const RenderOptions& options, int frames, std::uint64_t seed);

/// Detector performance accumulated over frames.
struct DetectionScore {
  int frames = 0;
  /// Targets fully visible with min_side_px at least the scoring threshold.
  int expected = 0;
  /// Expected targets detected with the right id near their true place.
  int matched = 0;
  /// Detections that match no drawn target (wrong id, or far from where that id was drawn).
  int false_detections = 0;
  /// Corner errors of matched targets: sum of squared distances [px^2], count, largest [px].
  double sum_squared_error_px2 = 0;
  int corners = 0;
  double max_error_px = 0;
  /// Sum over matched corners of e^T C^-1 e (C the reported covariance): about 2 per corner when the
  /// covariances are right.
  double sum_mahalanobis2 = 0;

  double detectionRate() const { return expected ? static_cast<double>(matched) / expected : 0.0; }
  double cornerRmsePx() const { return corners ? std::sqrt(sum_squared_error_px2 / corners) : 0.0; }
  /// Mean squared Mahalanobis distance per corner divided by its expectation 2 (1 when consistent).
  double covarianceConsistency() const { return corners ? sum_mahalanobis2 / (2.0 * corners) : 0.0; }
};

/// Adds one frame to `score`. A detection matches a drawn target of the same family and id (AprilTag
/// code; rectangle colour index) when its mean corner distance is below `match_distance_px` (for a
/// detection flagged rotation_ambiguous, in the better of the two orders turned by 180 deg); only
/// fully visible targets with min_side_px >= `min_side_px` count as expected and contribute errors.
void scoreFrame(const RenderedFrame& frame, const DetectionResult& result, DetectionScore& score,
                double min_side_px = 0, double match_distance_px = 5.0);

/// The rectangle id of a colour (its position in scenario::Colour).
inline int rectangleId(scenario::Colour colour) { return static_cast<int>(colour); }

}  // namespace daisy::vision
