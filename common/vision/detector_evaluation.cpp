#include "vision/detector_evaluation.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "scenario/truth.hpp"

namespace daisy::vision {
namespace {

constexpr int kAprilTagCodes = 587;  // 36h11
constexpr int kColours = 7;          // scenario::Colour

/// Axis-aligned bounds of a projected quadrilateral, grown by `grow` (per side) [px].
cv::Rect2d boundsOf(const std::array<Eigen::Vector2d, 4>& corners, double grow) {
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  for (const auto& c : corners) {
    x0 = std::min(x0, c.x());
    y0 = std::min(y0, c.y());
    x1 = std::max(x1, c.x());
    y1 = std::max(y1, c.y());
  }
  return {x0 - grow, y0 - grow, x1 - x0 + 2 * grow, y1 - y0 + 2 * grow};
}

}  // namespace

std::vector<scenario::Target> randomTargetLayout(const geometry::CameraModel& camera,
                                                 const TargetLayoutParams& params, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<int> ids(params.family == scenario::TargetFamily::kAprilTag36h11 ? kAprilTagCodes : kColours);
  std::iota(ids.begin(), ids.end(), 0);
  std::shuffle(ids.begin(), ids.end(), rng);

  std::vector<scenario::Target> targets;
  std::vector<cv::Rect2d> taken;
  const geometry::Pose T_G_C = geometry::Pose::Identity();
  const cv::Rect2d image(params.margin_px, params.margin_px, camera.width_px - 2 * params.margin_px,
                         camera.height_px - 2 * params.margin_px);
  for (int attempt = 0; attempt < 400 && static_cast<int>(targets.size()) < params.count; ++attempt) {
    scenario::Target target;
    target.family = params.family;
    const int id = ids[targets.size() % ids.size()];
    target.id = "t" + std::to_string(targets.size());
    const bool tag = params.family == scenario::TargetFamily::kAprilTag36h11;
    target.code = tag ? id : -1;
    target.colour = static_cast<scenario::Colour>(tag ? 0 : id);
    target.width_m = params.size_m;
    target.height_m = tag ? params.size_m : params.size_m / 2;

    // Face the camera (target z toward -z of C), then tilt about a random in-plane axis and turn.
    const double tilt = params.max_tilt_rad * std::sqrt(unit(rng));
    const double axis_angle = 2 * M_PI * unit(rng);
    const Eigen::Vector3d axis(std::cos(axis_angle), std::sin(axis_angle), 0);
    const Eigen::Matrix3d R_C_T = (Eigen::AngleAxisd(tilt, axis) *
                                   Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
                                   Eigen::AngleAxisd(2 * M_PI * unit(rng), Eigen::Vector3d::UnitZ()))
                                      .toRotationMatrix();
    const double side_px = params.min_side_px + unit(rng) * (params.max_side_px - params.min_side_px);
    const double depth = camera.fx * std::min(target.width_m, target.height_m) / side_px;
    const Eigen::Vector2d pixel(unit(rng) * camera.width_px, unit(rng) * camera.height_px);
    const Eigen::Vector2d n = camera.normalize(pixel);
    target.T_G_T.linear() = R_C_T;
    target.T_G_T.translation() = Eigen::Vector3d(n.x(), n.y(), 1.0) * depth;

    const scenario::TargetInImage seen = scenario::projectTarget(camera, T_G_C, target);
    if (!seen.in_front || !seen.facing || !seen.inside_image) continue;
    if (seen.min_side_px < params.min_side_px || seen.min_side_px > params.max_side_px) continue;
    // Room for the quiet zone (one cell of eight) and the margin.
    const double grow = (tag ? seen.min_side_px / 8 * 1.5 : 0) + params.margin_px;
    const cv::Rect2d bounds = boundsOf(seen.corners_px, grow);
    if ((bounds & image) != bounds) continue;
    if (std::any_of(taken.begin(), taken.end(), [&](const cv::Rect2d& r) { return (r & bounds).area() > 0; }))
      continue;
    taken.push_back(bounds);
    targets.push_back(target);
  }
  return targets;
}

std::vector<RenderedFrame> renderRandomFrames(const geometry::CameraModel& camera, const TargetLayoutParams& layout,
                                              const RenderOptions& options, int frames, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<RenderedFrame> out;
  out.reserve(static_cast<size_t>(std::max(frames, 0)));
  for (int i = 0; i < frames; ++i) {
    Renderer renderer(randomTargetLayout(camera, layout, rng), options);
    out.push_back(renderer.render(camera, geometry::Pose::Identity(), seed * 100003 + static_cast<std::uint64_t>(i)));
  }
  return out;
}

void scoreFrame(const RenderedFrame& frame, const DetectionResult& result, DetectionScore& score,
                double min_side_px, double match_distance_px) {
  ++score.frames;
  std::vector<bool> found(frame.targets.size(), false);
  for (const TargetDetection& detection : result.detections) {
    bool matched = false;
    for (size_t i = 0; i < frame.targets.size(); ++i) {
      const RenderedTarget& truth = frame.targets[i];
      const bool tag = truth.family == scenario::TargetFamily::kAprilTag36h11;
      if (tag != (detection.family == TargetFamily::kAprilTag36h11)) continue;
      if (detection.id != (tag ? truth.code : rectangleId(truth.colour))) continue;
      // A detection flagged rotation_ambiguous may start at the opposite corner (the truth turned by 180 deg).
      int shift = 0;
      double mean_distance = 1e300;
      for (int s = 0; s < (detection.rotation_ambiguous ? 4 : 1); s += 2) {
        double distance = 0;
        for (int k = 0; k < 4; ++k)
          distance += (detection.corners_px[k] - truth.corners_px[(k + s) % 4]).norm() / 4;
        if (distance < mean_distance) {
          mean_distance = distance;
          shift = s;
        }
      }
      if (!(mean_distance < match_distance_px)) continue;
      matched = true;
      if (found[i] || !truth.fully_visible || truth.min_side_px < min_side_px) break;
      found[i] = true;
      ++score.matched;
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector2d e = detection.corners_px[k] - truth.corners_px[(k + shift) % 4];
        score.sum_squared_error_px2 += e.squaredNorm();
        score.max_error_px = std::max(score.max_error_px, e.norm());
        score.sum_mahalanobis2 += e.dot(detection.corner_covariances_px2[k].inverse() * e);
        ++score.corners;
      }
      break;
    }
    if (!matched) ++score.false_detections;
  }
  for (const RenderedTarget& truth : frame.targets)
    if (truth.fully_visible && truth.min_side_px >= min_side_px) ++score.expected;
}

}  // namespace daisy::vision
