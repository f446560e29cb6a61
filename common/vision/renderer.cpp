#include "vision/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <stdexcept>

#include "scenario/truth.hpp"
#include "vision/render_background.hpp"
#include "vision/render_noise.hpp"

namespace daisy::vision {
namespace {

using geometry::CameraModel;
using geometry::Pose;
using scenario::Target;
using scenario::TargetFamily;

constexpr int kAprilTagBits = 6;              // 36h11: 6 x 6 data bits
constexpr int kAprilTagCells = 8;             // plus a one-cell black border: OpenCV's marker (side = size_m)
constexpr double kBackgroundDistanceM = 3.0;  // nominal distance of the ceiling for its apparent motion
constexpr int kBoundarySamplesPerEdge = 16;

/// A target's printed face: a grid of cells over the target plane, each a palette entry or empty.
struct Pattern {
  double x_left = 0, y_top = 0;           // target-frame coordinates of the grid's top-left (seen from front)
  double inv_cell_w = 0, inv_cell_h = 0;  // cells per metre
  int nx = 0, ny = 0;
  double width_m = 0, height_m = 0;  // extent of the grid, quiet zone included
  std::vector<std::uint8_t> cells;   // row-major from the top-left, palette indices
  // Palette: grey and BGR values of each index.
  std::vector<double> grey;
  std::vector<cv::Vec3d> bgr;
};

Pattern makePattern(const Target& target, const RenderOptions& options,
                    const cv::Ptr<cv::aruco::Dictionary>& dictionary) {
  Pattern p;
  if (target.family == TargetFamily::kAprilTag36h11) {
    const int q = options.quiet_zone_cells;
    const double cell = target.width_m / kAprilTagCells;
    p.nx = p.ny = kAprilTagCells + 2 * q;
    p.width_m = p.height_m = cell * p.nx;
    p.inv_cell_w = p.inv_cell_h = 1.0 / cell;
    cv::Mat marker;
    dictionary->drawMarker(target.code, kAprilTagCells, marker, 1);
    p.cells.assign(static_cast<std::size_t>(p.nx * p.ny), 1);  // white quiet zone
    for (int r = 0; r < kAprilTagCells; ++r)
      for (int c = 0; c < kAprilTagCells; ++c)
        p.cells[static_cast<std::size_t>((r + q) * p.nx + c + q)] = marker.at<uchar>(r, c) > 127 ? 1 : 0;
    p.grey = {options.black_level, options.white_level};
    p.bgr = {cv::Vec3d::all(options.black_level), cv::Vec3d::all(options.white_level)};
  } else {
    p.nx = p.ny = 1;
    p.width_m = target.width_m;
    p.height_m = target.height_m;
    p.inv_cell_w = 1.0 / target.width_m;
    p.inv_cell_h = 1.0 / target.height_m;
    p.cells = {0};
    const auto rgb = scenario::colourRgb(target.colour);
    p.bgr = {cv::Vec3d(rgb[2], rgb[1], rgb[0])};
    p.grey = {0.299 * rgb[0] + 0.587 * rgb[1] + 0.114 * rgb[2]};
  }
  p.x_left = -p.width_m / 2;
  p.y_top = p.height_m / 2;
  return p;
}

/// Palette index of the pattern at target-plane point (x, y); -1 outside the pattern.
inline int cellAt(const Pattern& p, double x, double y) {
  const double cx = (x - p.x_left) * p.inv_cell_w;
  const double cy = (p.y_top - y) * p.inv_cell_h;
  if (!(cx >= 0 && cy >= 0 && cx < p.nx && cy < p.ny)) return -1;
  return static_cast<int>(cy) * p.nx + static_cast<int>(cx);
}

bool radialMonotonic(const CameraModel& camera, const Eigen::Vector2d& n) {
  const double k1 = camera.distortion[0], k2 = camera.distortion[1], k3 = camera.distortion[4];
  const double r2 = n.squaredNorm();
  return 1 + r2 * (3 * k1 + r2 * (5 * k2 + r2 * 7 * k3)) > 0;
}

/// A rank-1 lattice of n points in the unit square, (i + 0.5) / n along x and ((i g) mod n + 0.5) / n
/// along y, with the generator g that spreads the points furthest apart. Every point has its own x and
/// its own y, so an edge along a pixel axis is resolved to 1/n of a pixel (a square grid of the same
/// count resolves it to only 1/sqrt(n)).
std::vector<Eigen::Vector2d> latticeSamples(int n) {
  auto point = [n](int i, int g) { return Eigen::Vector2d((i + 0.5) / n, ((i * g) % n + 0.5) / n); };
  int best_g = 1;
  double best_distance = -1;
  for (int g = 1; g < n; ++g) {
    if (std::gcd(g, n) != 1) continue;  // otherwise the y values are not a permutation: biased
    double min_distance = 1e9;
    for (int i = 1; i < n; ++i) {  // distance from point 0 on the torus (a lattice: the same for all)
      Eigen::Vector2d d = (point(i, g) - point(0, g)).cwiseAbs();
      d = d.cwiseMin(Eigen::Vector2d::Ones() - d);
      min_distance = std::min(min_distance, d.norm());
    }
    if (min_distance > best_distance + 1e-12) {
      best_distance = min_distance;
      best_g = g;
    }
  }
  std::vector<Eigen::Vector2d> samples;
  for (int i = 0; i < n; ++i) samples.push_back(point(i, best_g));
  return samples;
}

bool sameCamera(const CameraModel& a, const CameraModel& b) {
  return a.width_px == b.width_px && a.height_px == b.height_px && a.fx == b.fx && a.fy == b.fy &&
         a.cx == b.cx && a.cy == b.cy && a.distortion == b.distortion;
}

void checkOptions(const RenderOptions& o) {
  auto finite_non_negative = [](double v) { return std::isfinite(v) && v >= 0; };
  if (!finite_non_negative(o.intensity_sigma))
    throw std::invalid_argument("RenderOptions.intensity_sigma must be >= 0");
  if (o.intensity_sigma > 100) throw std::invalid_argument("RenderOptions.intensity_sigma must be <= 100");
  if (!finite_non_negative(o.blur_sigma_px))
    throw std::invalid_argument("RenderOptions.blur_sigma_px must be >= 0");
  if (!std::isfinite(o.exposure_gain) || o.exposure_gain < 0)
    throw std::invalid_argument("RenderOptions.exposure_gain must be >= 0");
  if (!std::isfinite(o.exposure_offset))
    throw std::invalid_argument("RenderOptions.exposure_offset must be finite");
  if (o.supersampling < 1 || o.supersampling > 16)
    throw std::invalid_argument("RenderOptions.supersampling must be in 1..16");
  if (o.quiet_zone_cells < 0) throw std::invalid_argument("RenderOptions.quiet_zone_cells must be >= 0");
  const auto& b = o.occlusion;
  if (b.left_px < 0 || b.top_px < 0 || b.right_px < 0 || b.bottom_px < 0)
    throw std::invalid_argument("RenderOptions.occlusion bands must be >= 0");
  checkEffects(o.effects);
}

void checkTarget(const Target& t) {
  if (!(t.width_m > 0) || !(t.height_m > 0) || !std::isfinite(t.width_m) || !std::isfinite(t.height_m))
    throw std::invalid_argument("target " + t.id + ": size must be > 0");
  if (t.family == TargetFamily::kAprilTag36h11 && (t.code < 0 || t.code >= 587))
    throw std::invalid_argument("target " + t.id + ": AprilTag 36h11 code must be in 0..586");
}

/// Inside an occluder band (pixel coordinates, OpenCV convention)?
bool occluded(const BorderOcclusion& b, int width, int height, double x, double y) {
  return x < b.left_px - 0.5 || y < b.top_px - 0.5 || x > width - b.right_px - 0.5 ||
         y > height - b.bottom_px - 0.5;
}

/// Crossing-number test of a point against a closed polygon.
bool insidePolygon(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p) {
  bool inside = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

}  // namespace

RenderOptions renderOptionsFrom(const scenario::Noise& noise) {
  RenderOptions options;
  options.intensity_sigma = noise.intensity_sigma;
  options.blur_sigma_px = noise.blur_sigma_px;
  options.effects = noise.effects;
  options.seed = noise.seed;
  return options;
}

struct Renderer::Impl {
  std::vector<Target> targets;
  RenderOptions options;
  cv::Ptr<cv::aruco::Dictionary> dictionary =
      cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11);
  std::vector<Pattern> patterns;
  const BackgroundTextures* background = nullptr;
  std::shared_ptr<const NoiseTable> noise;
  /// Sub-sample offsets within a pixel, in [0, 1)^2 from the pixel's top-left corner.
  std::vector<Eigen::Vector2d> subsamples;
  // Undistorted normalized coordinates at pixel corners (u - 0.5, v - 0.5), (w + 1) x (h + 1).
  std::optional<CameraModel> map_camera;
  std::vector<cv::Vec2f> corner_map;

  void prepare() {
    checkOptions(options);
    patterns.clear();
    for (const Target& t : targets) {
      checkTarget(t);
      patterns.push_back(makePattern(t, options, dictionary));
    }
    background = &sharedBackground(options.background);
    subsamples = latticeSamples(options.supersampling * options.supersampling);
    if (options.intensity_sigma <= 0) {
      noise.reset();
    } else {
      noise = sharedNoiseTable(options.intensity_sigma, options.seed);
    }
  }

  /// Starts a lazily filled corner map for `camera` (kept while the camera stays the same).
  void prepareCornerMap(const CameraModel& camera) {
    if (map_camera && sameCamera(*map_camera, camera)) return;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    corner_map.assign(static_cast<std::size_t>(camera.width_px + 1) * (camera.height_px + 1),
                      cv::Vec2f(nan, nan));
    map_camera = camera;
  }

  /// Undistorted normalized coordinates of the pixel corner (cu - 0.5, cv - 0.5), computed on first use:
  /// only the corners inside target bounding boxes are ever needed.
  const cv::Vec2f& cornerMapAt(int cu, int cv_) {
    cv::Vec2f& entry = corner_map[static_cast<std::size_t>(cv_) * (map_camera->width_px + 1) + cu];
    if (std::isnan(entry[0])) {
      const Eigen::Vector2d n = map_camera->normalize({cu - 0.5, cv_ - 0.5});
      entry = cv::Vec2f(static_cast<float>(n.x()), static_cast<float>(n.y()));
    }
    return entry;
  }

  template <int kChannels>
  void drawTarget(cv::Mat& image, const CameraModel& camera, const Pattern& p, const Eigen::Matrix3d& H_T_n,
                  const cv::Rect& box, bool compare_values);

  /// The optical image (background, targets, occluder bands) and its truth, before optics and sensor.
  RenderedFrame drawScene(const CameraModel& camera, const Pose& T_G_C);
  /// Optics, blur, exposure, noise and compression, in place.
  void finish(cv::Mat& image, std::uint64_t frame_seed) const;
  RenderedFrame render(const CameraModel& camera, const Pose& T_G_C, std::uint64_t frame_seed) {
    RenderedFrame frame = drawScene(camera, T_G_C);
    finish(frame.image, frame_seed);
    return frame;
  }
  /// A scenario camera over its exposure (motion blur), Renderer::render's contract.
  RenderedFrame renderExposure(const scenario::Vehicle& vehicle, const scenario::Camera& camera, double t_s,
                               std::uint64_t frame_seed);
};

/// Area-samples one target over `box`: pixel corners are mapped to the target plane; a pixel whose
/// four corners fall in one cell takes that cell's value, any other is supersampled N x N.
template <int kChannels>
void Renderer::Impl::drawTarget(cv::Mat& image, const CameraModel& camera, const Pattern& p,
                                const Eigen::Matrix3d& H_T_n, const cv::Rect& box, bool compare_values) {
  const bool distorted = camera.hasDistortion();
  const double inv_fx = 1.0 / camera.fx, inv_fy = 1.0 / camera.fy;
  const int corners_w = box.width + 1;
  // Normalized coordinates of the point (fu, fv) in [0, 1)^2 of the pixel whose top-left corner has
  // corner indices (cu, cv); with distortion, bilinear between the pixel's four corner-map entries.
  auto normalizedAt = [&](int cu, int cv_, double fu, double fv) -> Eigen::Vector2d {
    if (!distorted) return {((cu - 0.5 + fu) - camera.cx) * inv_fx, ((cv_ - 0.5 + fv) - camera.cy) * inv_fy};
    const cv::Vec2f& a = cornerMapAt(cu, cv_);
    if (fu == 0 && fv == 0) return {a[0], a[1]};
    const cv::Vec2f& b = cornerMapAt(cu + 1, cv_);
    const cv::Vec2f& c = cornerMapAt(cu, cv_ + 1);
    const cv::Vec2f& d = cornerMapAt(cu + 1, cv_ + 1);
    const double x = (1 - fv) * ((1 - fu) * a[0] + fu * b[0]) + fv * ((1 - fu) * c[0] + fu * d[0]);
    const double y = (1 - fv) * ((1 - fu) * a[1] + fu * b[1]) + fv * ((1 - fu) * c[1] + fu * d[1]);
    return {x, y};
  };
  auto cellOfNormalized = [&](const Eigen::Vector2d& n) {
    const Eigen::Vector3d q = H_T_n * Eigen::Vector3d(n.x(), n.y(), 1.0);
    if (!(q.z() > 0)) return -1;
    return cellAt(p, q.x() / q.z(), q.y() / q.z());
  };

  // A pixel whose four corners fall in one cell lies inside it (cells are convex). When cells are at
  // least 2 px wide, corners of equal value suffice: a different cell between them would have to be
  // narrower than the pixel (only a cell's tip can slip in, a negligible area).
  auto key = [&](int cell) {
    if (cell < 0) return -1;
    return compare_values ? static_cast<int>(p.cells[static_cast<std::size_t>(cell)]) : cell;
  };
  std::vector<int> upper(static_cast<std::size_t>(corners_w)), lower(static_cast<std::size_t>(corners_w));
  // Without distortion the target plane is one homography from pixel-corner indices away: (cu, cv)
  // is the pixel point (cu - 0.5, cv - 0.5), normalized by K^-1.
  Eigen::Matrix3d A_n_corner;
  A_n_corner << 1 / camera.fx, 0, -(0.5 + camera.cx) / camera.fx, 0, 1 / camera.fy,
      -(0.5 + camera.cy) / camera.fy, 0, 0, 1;
  const Eigen::Matrix3d H_T_corner = H_T_n * A_n_corner;
  auto cellOfPlane = [&](const Eigen::Vector3d& q) {
    if (!(q.z() > 0)) return -1;
    return cellAt(p, q.x() / q.z(), q.y() / q.z());
  };
  auto fillCornerRow = [&](int corner_v, std::vector<int>& row) {
    if (distorted) {
      for (int i = 0; i < corners_w; ++i)
        row[static_cast<std::size_t>(i)] = cellOfNormalized(normalizedAt(box.x + i, corner_v, 0, 0));
      return;
    }
    const Eigen::Vector3d base = H_T_corner * Eigen::Vector3d(box.x, corner_v, 1.0);
    const Eigen::Vector3d step = H_T_corner.col(0);
    for (int i = 0; i < corners_w; ++i) row[static_cast<std::size_t>(i)] = cellOfPlane(base + i * step);
  };
  fillCornerRow(box.y, upper);
  const double inv_samples = 1.0 / static_cast<double>(subsamples.size());
  for (int v = box.y; v < box.y + box.height; ++v) {
    fillCornerRow(v + 1, lower);
    uchar* row = image.ptr<uchar>(v);
    for (int i = 0; i < box.width; ++i) {
      const int u = box.x + i;
      const int c00 = upper[static_cast<std::size_t>(i)], c01 = upper[static_cast<std::size_t>(i + 1)];
      const int c10 = lower[static_cast<std::size_t>(i)], c11 = lower[static_cast<std::size_t>(i + 1)];
      uchar* pixel = row + u * kChannels;
      const int k00 = key(c00), k01 = key(c01), k10 = key(c10), k11 = key(c11);
      if (k00 == k01 && k00 == k10 && k00 == k11) {
        if (c00 < 0) continue;  // background only
        const int entry = p.cells[static_cast<std::size_t>(c00)];
        if constexpr (kChannels == 1) {
          pixel[0] = cv::saturate_cast<uchar>(p.grey[static_cast<std::size_t>(entry)]);
        } else {
          for (int k = 0; k < 3; ++k)
            pixel[k] = cv::saturate_cast<uchar>(p.bgr[static_cast<std::size_t>(entry)][k]);
        }
        continue;
      }
      // An edge crosses this pixel: average the lattice sub-samples within it.
      double sum[3] = {0, 0, 0};
      int background_samples = 0;
      const Eigen::Vector3d q_pixel = H_T_corner * Eigen::Vector3d(u, v, 1.0);
      for (const Eigen::Vector2d& offset : subsamples) {
        const int cell =
            distorted
                ? cellOfNormalized(normalizedAt(u, v, offset.x(), offset.y()))
                : cellOfPlane(q_pixel + offset.x() * H_T_corner.col(0) + offset.y() * H_T_corner.col(1));
        if (cell < 0) {
          ++background_samples;
          continue;
        }
        const auto entry = static_cast<std::size_t>(p.cells[static_cast<std::size_t>(cell)]);
        if constexpr (kChannels == 1) {
          sum[0] += p.grey[entry];
        } else {
          for (int k = 0; k < 3; ++k) sum[k] += p.bgr[entry][k];
        }
      }
      for (int k = 0; k < kChannels; ++k)
        pixel[k] = cv::saturate_cast<uchar>((sum[k] + background_samples * pixel[k]) * inv_samples);
    }
    std::swap(upper, lower);
  }
}

RenderedFrame Renderer::Impl::drawScene(const CameraModel& camera, const Pose& T_G_C) {
  if (!camera.isValid()) throw std::invalid_argument("Renderer::render: invalid camera model");
  const bool grey = options.format == PixelFormat::kGrey8;
  const int width = camera.width_px, height = camera.height_px;
  RenderedFrame frame;
  frame.T_G_C = T_G_C;

  // Background: the periodic texture shifted by the camera's motion as if the texture were a plane
  // kBackgroundDistanceM away (an approximation: rotation does not move it).
  const Eigen::Vector3d t_C = T_G_C.linear().transpose() * T_G_C.translation();
  const int offset_x = static_cast<int>(std::lround(t_C.x() * camera.fx / kBackgroundDistanceM));
  const int offset_y = static_cast<int>(std::lround(t_C.y() * camera.fy / kBackgroundDistanceM));
  copyPeriodicWindow(grey ? background->grey : background->bgr, offset_x, offset_y, width, height,
                     frame.image);

  if (camera.hasDistortion()) prepareCornerMap(camera);
  const Pose T_C_G = T_G_C.inverse();
  const BorderOcclusion& bands = options.occlusion;
  auto insideImage = [&](const Eigen::Vector2d& px) {
    return px.x() >= -0.5 && px.y() >= -0.5 && px.x() <= width - 0.5 && px.y() <= height - 0.5 &&
           !occluded(bands, width, height, px.x(), px.y());
  };

  // Where each target falls in the image.
  struct Placement {
    std::size_t index = 0;
    Eigen::Matrix3d H_T_n;
    cv::Rect box;
    std::vector<Eigen::Vector2d> outline_px;  // the printed area's boundary, quiet zone included
    bool outline_visible = true;
    double depth_m = 0;
    scenario::TargetInImage seen;
  };
  std::vector<Placement> placements;
  for (std::size_t index = 0; index < targets.size(); ++index) {
    const Target& target = targets[index];
    const Pattern& pattern = patterns[index];
    const Pose T_C_T = T_C_G * target.T_G_T;
    if (!(T_C_T.inverse().translation().z() > 0)) continue;  // seen from behind
    // The pattern's boundary, quiet zone included, must be in front of the camera (targets that
    // cross the camera's plane are not drawn).
    Placement placement;
    placement.index = index;
    placement.depth_m = T_C_T.translation().z();
    bool in_front = true;
    const double xs[4] = {pattern.x_left, pattern.x_left + pattern.width_m, pattern.x_left + pattern.width_m,
                          pattern.x_left};
    const double ys[4] = {pattern.y_top, pattern.y_top, pattern.y_top - pattern.height_m,
                          pattern.y_top - pattern.height_m};
    const int samples = camera.hasDistortion() ? kBoundarySamplesPerEdge : 1;
    for (int edge = 0; edge < 4 && in_front; ++edge)
      for (int s = 0; s < samples; ++s) {
        const double a = static_cast<double>(s) / samples;
        const Eigen::Vector3d p_T((1 - a) * xs[edge] + a * xs[(edge + 1) % 4],
                                  (1 - a) * ys[edge] + a * ys[(edge + 1) % 4], 0);
        const Eigen::Vector3d p_C = T_C_T * p_T;
        if (!(p_C.z() > 0) || !radialMonotonic(camera, p_C.head<2>() / p_C.z())) {
          in_front = false;
          break;
        }
        placement.outline_px.push_back(camera.pixelOf(p_C.head<2>() / p_C.z()));
        if (!insideImage(placement.outline_px.back())) placement.outline_visible = false;
      }
    if (!in_front) continue;
    double min_x = 1e300, max_x = -1e300, min_y = 1e300, max_y = -1e300;
    for (const Eigen::Vector2d& px : placement.outline_px) {
      min_x = std::min(min_x, px.x());
      max_x = std::max(max_x, px.x());
      min_y = std::min(min_y, px.y());
      max_y = std::max(max_y, px.y());
    }
    const double margin = camera.hasDistortion() ? 2.0 : 1.0;
    const int x0 = std::max(0, static_cast<int>(std::floor(min_x - margin)));
    const int y0 = std::max(0, static_cast<int>(std::floor(min_y - margin)));
    const int x1 = std::min(width - 1, static_cast<int>(std::ceil(max_x + margin)));
    const int y1 = std::min(height - 1, static_cast<int>(std::ceil(max_y + margin)));
    if (x1 < x0 || y1 < y0) continue;  // entirely outside the image
    placement.box = cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
    // Plane homography: normalized image point n ~ [r1 r2 t] (x, y, 1) for target-plane (x, y).
    Eigen::Matrix3d H_n_T;
    H_n_T.col(0) = T_C_T.linear().col(0);
    H_n_T.col(1) = T_C_T.linear().col(1);
    H_n_T.col(2) = T_C_T.translation();
    placement.H_T_n = H_n_T.inverse();
    placement.seen = scenario::projectTarget(camera, T_G_C, target, index);
    placements.push_back(std::move(placement));
  }

  // Painter's order: the farthest first, so nearer targets hide what is behind them.
  std::vector<const Placement*> draw_order;
  for (const Placement& placement : placements) draw_order.push_back(&placement);
  std::stable_sort(draw_order.begin(), draw_order.end(),
                   [](const Placement* a, const Placement* b) { return a->depth_m > b->depth_m; });
  for (const Placement* placement : draw_order) {
    const Target& target = targets[placement->index];
    const double cell_px = placement->seen.min_side_px / kAprilTagCells;
    const bool compare_values = target.family == TargetFamily::kRectangle || cell_px >= 2.0;
    if (grey)
      drawTarget<1>(frame.image, camera, patterns[placement->index], placement->H_T_n, placement->box,
                    compare_values);
    else
      drawTarget<3>(frame.image, camera, patterns[placement->index], placement->H_T_n, placement->box,
                    compare_values);
  }

  // Truth, in scenario order: a corner is visible when inside the image, clear of the occluder bands
  // and not under a nearer target.
  auto hiddenByNearer = [&](const Placement& self, const Eigen::Vector2d& px) {
    for (const Placement& other : placements)
      if (&other != &self && other.depth_m < self.depth_m && insidePolygon(other.outline_px, px)) return true;
    return false;
  };
  for (const Placement& placement : placements) {
    const Target& target = targets[placement.index];
    RenderedTarget truth;
    truth.target_index = placement.index;
    truth.target_id = target.id;
    truth.family = target.family;
    truth.code = target.code;
    truth.colour = target.colour;
    truth.corners_px = placement.seen.corners_px;
    truth.min_side_px = placement.seen.min_side_px;
    for (std::size_t i = 0; i < 4; ++i)
      truth.corner_visible[i] =
          insideImage(truth.corners_px[i]) && !hiddenByNearer(placement, truth.corners_px[i]);
    truth.fully_visible = placement.outline_visible;
    for (const Eigen::Vector2d& px : placement.outline_px)
      if (truth.fully_visible && hiddenByNearer(placement, px)) truth.fully_visible = false;
    frame.targets.push_back(std::move(truth));
  }

  const cv::Scalar band_level = cv::Scalar::all(bands.level);
  if (bands.left_px > 0)
    frame.image(cv::Rect(0, 0, std::min(bands.left_px, width), height)).setTo(band_level);
  if (bands.top_px > 0) frame.image(cv::Rect(0, 0, width, std::min(bands.top_px, height))).setTo(band_level);
  if (bands.right_px > 0) {
    const int w = std::min(bands.right_px, width);
    frame.image(cv::Rect(width - w, 0, w, height)).setTo(band_level);
  }
  if (bands.bottom_px > 0) {
    const int h = std::min(bands.bottom_px, height);
    frame.image(cv::Rect(0, height - h, width, h)).setTo(band_level);
  }
  return frame;
}

void Renderer::Impl::finish(cv::Mat& image, std::uint64_t frame_seed) const {
  const CameraEffects& effects = options.effects;
  const std::uint64_t seed = mixSeed(options.seed, frame_seed);
  applyOptics(image, effects, options.seed);
  if (options.blur_sigma_px > 0)
    cv::GaussianBlur(image, image, cv::Size(0, 0), options.blur_sigma_px, options.blur_sigma_px,
                     cv::BORDER_REFLECT_101);
  if (effects.full_well_electrons > 0 || effects.read_noise > 0)
    applySensorNoise(image, effects, options.exposure_gain, options.exposure_offset, seed);
  else if (noise)
    noise->apply(image, options.exposure_gain, options.exposure_offset, seed);
  else
    applyExposure(image, options.exposure_gain, options.exposure_offset);
  applyDemosaicing(image, effects);
  applyJpeg(image, effects);
}

RenderedFrame Renderer::Impl::renderExposure(const scenario::Vehicle& vehicle, const scenario::Camera& camera,
                                             double t_s, std::uint64_t frame_seed) {
  const double exposure = options.effects.exposure_s;
  RenderedFrame middle = drawScene(camera.intrinsics, scenario::cameraPoseAt(vehicle, camera, t_s));
  if (exposure > 0) {
    // Sub-frames enough that a target corner moves at most 0.75 px from one to the next.
    const Pose T_a = scenario::cameraPoseAt(vehicle, camera, t_s - 0.5 * exposure);
    const Pose T_b = scenario::cameraPoseAt(vehicle, camera, t_s + 0.5 * exposure);
    double motion_px = 0;
    for (const RenderedTarget& drawn : middle.targets) {
      const auto a = scenario::projectTarget(camera.intrinsics, T_a, targets[drawn.target_index]);
      const auto b = scenario::projectTarget(camera.intrinsics, T_b, targets[drawn.target_index]);
      if (!a.in_front || !b.in_front) continue;
      for (std::size_t i = 0; i < 4; ++i) motion_px = std::max(motion_px, (a.corners_px[i] - b.corners_px[i]).norm());
    }
    int n = std::min(9, static_cast<int>(std::ceil(motion_px / 0.75)));
    if (n % 2 == 0) ++n;
    if (n > 1) {
      cv::Mat sum;
      middle.image.convertTo(sum, CV_32F);
      for (int i = 0; i < n; ++i) {
        if (i == n / 2) continue;  // the middle one, already drawn
        const double t = t_s - 0.5 * exposure + exposure * (i + 0.5) / n;
        const RenderedFrame sub = drawScene(camera.intrinsics, scenario::cameraPoseAt(vehicle, camera, t));
        cv::accumulate(sub.image, sum);
      }
      sum.convertTo(middle.image, middle.image.type(), 1.0 / n);
    }
  }
  finish(middle.image, frame_seed);
  return middle;
}

Renderer::Renderer(std::vector<scenario::Target> targets, RenderOptions options)
    : impl_(std::make_unique<Impl>()) {
  impl_->targets = std::move(targets);
  impl_->options = options;
  impl_->prepare();
}

Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

RenderedFrame Renderer::render(const CameraModel& camera, const Pose& T_G_C, std::uint64_t frame_seed) {
  return impl_->render(camera, T_G_C, frame_seed);
}

RenderedFrame Renderer::render(const scenario::Vehicle& vehicle, const scenario::Camera& camera, double t_s) {
  std::uint64_t camera_hash = 1469598103934665603ULL;  // FNV-1a of the camera id
  for (char c : camera.id) camera_hash = (camera_hash ^ static_cast<unsigned char>(c)) * 1099511628211ULL;
  const auto t_ns = static_cast<std::uint64_t>(std::llround(t_s * 1e9));
  return impl_->renderExposure(vehicle, camera, t_s, mixSeed(camera_hash, t_ns));
}

const RenderOptions& Renderer::options() const { return impl_->options; }

void Renderer::setOptions(const RenderOptions& options) {
  checkOptions(options);
  impl_->options = options;
  impl_->prepare();
}

void Renderer::setTargets(std::vector<scenario::Target> targets) {
  for (const Target& target : targets) checkTarget(target);
  impl_->targets = std::move(targets);
  impl_->prepare();
}

void Renderer::setTargetPose(std::size_t index, const geometry::Pose& T_G_T) {
  impl_->targets.at(index).T_G_T = T_G_T;
}

const std::vector<scenario::Target>& Renderer::targets() const { return impl_->targets; }

}  // namespace daisy::vision
