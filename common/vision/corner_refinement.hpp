#pragma once
/// Sub-pixel refinement of a quadrilateral's corners from its four edges.
///
/// Each edge is sampled at up to `max_samples_per_edge` points; at each one the intensity profile along
/// the edge normal is searched for the first strong dark-to-bright step from the inside, and the edge
/// point is the centroid of the profile's differences under a flat-topped window centred on it (exact
/// for an anti-aliased step at any sub-pixel phase, unbiased for a symmetric blur). The edge points are undistorted through the camera, a line is fitted to each edge by
/// total least squares with one pass of outlier rejection, and adjacent lines are intersected. Lines are
/// straight only without distortion, which is why the fit runs in undistorted pixels.
///
/// Uncertainty: per edge the residual variance sigma^2 gives var(offset) = sigma^2 / N and
/// var(angle) = sigma^2 / sum(t_i^2) (t_i the positions along the edge); both are propagated to each
/// corner through the intersection's Jacobian, then to distorted pixels through the lens model's. The
/// variances are inflated by (1 + rho) / (1 - rho) for the lag-1 correlation rho of neighbouring
/// residuals, and a floor (corner_floor_sigma_px) is added; tests compare them with measured errors.

#include <Eigen/Core>
#include <array>
#include <opencv2/core/mat.hpp>
#include <string>

#include "geometry/camera.hpp"
#include "vision/detector.hpp"

namespace daisy::vision {

/// Parameters of refineQuadCorners; defaults suit AprilTags of 30 px and more at noise sigma <= 8.
struct CornerRefinementParams {
  /// Half-width of the search along each edge normal [px]; capped by `max_search_fraction` * edge length.
  double search_half_width_px = 2.5;
  /// Cap on the search half-width as a fraction of the edge length (AprilTag: half a bit cell = 1/16).
  double max_search_fraction = 1.0 / 16.0;
  /// Samples closer than this to a corner are skipped (the other edge disturbs them) [px].
  double corner_margin_px = 3.0;
  /// Most samples per edge.
  int max_samples_per_edge = 32;
  /// Fewest accepted samples per edge for a line fit.
  int min_samples_per_edge = 6;
  /// Smallest intensity step across an edge (bright minus dark) for a sample to count [grey levels].
  double min_edge_contrast = 12.0;
  /// Refinement passes; the second searches a narrower band around the first's result.
  int iterations = 2;
  /// A refined corner may move at most this far from its initial estimate [px].
  double max_corner_shift_px = 4.0;
  /// Lower bound on the per-point edge noise used in the covariance [px]; keeps noise-free images from
  /// producing covariances far below what quantisation allows.
  double min_edge_sigma_px = 0.02;
  /// Isotropic standard deviation added to every corner [px]: the part of the error that does not
  /// average out along an edge (interpolation and rendering bias). With it the mean squared
  /// Mahalanobis distance per corner is 0.75-0.95 of its expectation on rendered tags at sigma 0-8.
  double corner_floor_sigma_px = 0.005;
};

/// Refined corners of one quadrilateral, or a failure reason.
struct RefinedQuad {
  bool ok = false;
  std::string failure;  ///< why refinement failed; empty when ok.
  std::array<Eigen::Vector2d, 4> corners_px{};                  ///< distorted pixels.
  std::array<Eigen::Matrix2d, 4> corner_covariances_px2{};      ///< [px^2].
  std::array<Eigen::Vector2d, 4> undistorted_corners_px{};      ///< K * normalize(corners_px).
  std::array<Eigen::Matrix2d, 4> undistorted_covariances_px2{};  ///< [px^2].
};

/// Refines `initial_px` (corners in order; edge k joins corner k and k+1) on a single-channel 8-bit
/// image whose quad interior is darker than its surroundings along every edge. `camera` must be valid.
/// Returns ok = false (with a reason) when an edge has too few usable samples, a corner would move more
/// than max_corner_shift_px, or the lines do not intersect.
RefinedQuad refineQuadCorners(const cv::Mat& grey, const geometry::CameraModel& camera,
                              const std::array<Eigen::Vector2d, 4>& initial_px,
                              const CornerRefinementParams& params = {});

/// Gives `detection` its final corners: those of `refined` when refined.ok (refined = true), else keeps
/// its coarse corners_px with covariance fallback_sigma_px^2 * I and their undistorted copies
/// (refined = false). Returns refined.ok.
bool adoptCorners(const RefinedQuad& refined, const geometry::CameraModel& camera, double fallback_sigma_px,
                  TargetDetection& detection);

}  // namespace daisy::vision
