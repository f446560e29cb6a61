#include "vision/corner_refinement.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <vector>

namespace daisy::vision {
namespace {

/// Maps between distorted pixels and undistorted pixels (K * normalized) of one camera.
class PixelMap {
 public:
  explicit PixelMap(const geometry::CameraModel& camera) : camera_(camera), distorted_(camera.hasDistortion()) {}

  bool distorted() const { return distorted_; }

  Eigen::Vector2d undistort(const Eigen::Vector2d& p) const {
    if (!distorted_) return p;
    const Eigen::Vector2d n = camera_.normalize(p);
    return {camera_.fx * n.x() + camera_.cx, camera_.fy * n.y() + camera_.cy};
  }

  Eigen::Vector2d distort(const Eigen::Vector2d& u) const {
    if (!distorted_) return u;
    return camera_.pixelOf({(u.x() - camera_.cx) / camera_.fx, (u.y() - camera_.cy) / camera_.fy});
  }

  /// Jacobian of distort() at undistorted pixel u.
  Eigen::Matrix2d distortJacobian(const Eigen::Vector2d& u) const {
    if (!distorted_) return Eigen::Matrix2d::Identity();
    constexpr double kStep = 0.25;
    Eigen::Matrix2d J;
    for (int axis = 0; axis < 2; ++axis) {
      Eigen::Vector2d delta = Eigen::Vector2d::Zero();
      delta[axis] = kStep;
      J.col(axis) = (distort(u + delta) - distort(u - delta)) / (2 * kStep);
    }
    return J;
  }

 private:
  const geometry::CameraModel& camera_;
  bool distorted_;
};

/// Bilinear sample of an 8-bit single-channel image; false when (x, y) is not inside the pixel grid.
inline bool sampleBilinear(const cv::Mat& image, double x, double y, double& value) {
  if (!(x >= 0 && y >= 0 && x < image.cols - 1 && y < image.rows - 1)) return false;
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const double fx = x - x0, fy = y - y0;
  const uint8_t* row0 = image.ptr<uint8_t>(y0) + x0;
  const uint8_t* row1 = image.ptr<uint8_t>(y0 + 1) + x0;
  value = (1 - fy) * ((1 - fx) * row0[0] + fx * row0[1]) + fy * ((1 - fx) * row1[0] + fx * row1[1]);
  return true;
}

/// A fitted edge line in undistorted pixels: centroid, unit direction, and the variances of its offset
/// along the normal and of its angle.
struct EdgeLine {
  Eigen::Vector2d centroid;
  Eigen::Vector2d direction;
  double offset_variance = 0;
  double angle_variance = 0;
};

/// Total least squares line through points; false when degenerate.
bool fitLine(const std::vector<Eigen::Vector2d>& points, Eigen::Vector2d& centroid, Eigen::Vector2d& direction) {
  if (points.size() < 2) return false;
  centroid.setZero();
  for (const auto& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const auto& p : points) scatter += (p - centroid) * (p - centroid).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(scatter);
  direction = solver.eigenvectors().col(1);  // largest eigenvalue: along the edge
  return solver.eigenvalues()(1) > 0;
}

/// Locates the dark-to-bright step along `normal` from `origin` (distorted pixels); the step position
/// is returned as an offset along the normal [px].
bool locateStep(const cv::Mat& grey, const Eigen::Vector2d& origin, const Eigen::Vector2d& normal,
                double half_width, double min_contrast, double& offset) {
  constexpr double kStep = 0.5;      // profile spacing [px]
  constexpr double kLevelFar = 2.0;   // profile margin beyond the search band [px]
  const int n_search = static_cast<int>(std::floor(half_width / kStep));
  const int n_pad = static_cast<int>(kLevelFar / kStep);
  const int n = 2 * (n_search + n_pad) + 1;
  double profile[64];
  if (n > 64) return false;
  const double s0 = -(n_search + n_pad) * kStep;
  for (int j = 0; j < n; ++j) {
    const Eigen::Vector2d p = origin + (s0 + j * kStep) * normal;
    if (!sampleBilinear(grey, p.x(), p.y(), profile[j])) return false;
  }
  // The first strong rise from the inside: the local maximum nearest the inside whose rise is at least
  // half the band's steepest. Not simply the steepest: a darker structure just outside the target
  // (a roof beam) makes a second step, which may be the steeper one.
  double rises[64];
  double max_rise = 0;
  for (int j = n_pad; j < n - n_pad; ++j) {
    rises[j] = profile[j + 2] + profile[j + 1] - profile[j - 1] - profile[j - 2];
    max_rise = std::max(max_rise, rises[j]);
  }
  if (!(max_rise > 0)) return false;
  int best = -1;
  for (int j = n_pad; j < n - n_pad && best < 0; ++j) {
    if (rises[j] < 0.5 * max_rise) continue;
    while (j + 1 < n - n_pad && rises[j + 1] >= rises[j]) ++j;  // climb to the local maximum
    best = j;
  }
  if (best < 0) return false;
  // Edge position: centroid of the profile's differences under a window centred on the estimate and
  // moved until it is centred on the centroid (mean shift). The window is flat over +-1.5 px, where a
  // sharp anti-aliased step has all its differences (there the centroid is exact whatever the
  // sub-pixel phase, where a mid-level crossing of the interpolated profile is off by up to 0.1 px on
  // axis-aligned edges), and tapers linearly to zero at +-2 px so that a blurred step is cut smoothly.
  constexpr double kFlat = 1.5 / kStep, kTaper = 2.0 / kStep;  // [samples]
  double centre = best + 0.5;
  for (int pass = 0; pass < 4; ++pass) {
    double sum = 0, moment = 0, weight_sum = 0;
    for (int j = 0; j + 1 < n; ++j) {
      const double distance = std::abs(j + 0.5 - centre);
      const double w = distance <= kFlat ? 1.0 : std::max(0.0, (kTaper - distance) / (kTaper - kFlat));
      if (w == 0) continue;
      const double d = profile[j + 1] - profile[j];
      sum += w * d;
      moment += w * (j + 0.5) * d;
      weight_sum += w;
    }
    if (sum < min_contrast || weight_sum == 0) return false;
    const double next = moment / sum;
    if (std::abs(next - centre) < 1e-3) {
      centre = next;
      break;
    }
    centre = next;
  }
  if (!(std::abs(centre - (best + 0.5)) <= kFlat)) return false;
  const double best_crossing = centre;
  offset = s0 + best_crossing * kStep;
  return true;
}

/// Samples one edge (undistorted corners a_u -> b_u) and fits its line; false with a reason on failure.
bool refineEdge(const cv::Mat& grey, const PixelMap& map, const Eigen::Vector2d& a_u, const Eigen::Vector2d& b_u,
                const Eigen::Vector2d& centre_u, double half_width, const CornerRefinementParams& params,
                EdgeLine& line) {
  const Eigen::Vector2d edge = b_u - a_u;
  const double length = edge.norm();
  const double margin = std::max(params.corner_margin_px, 0.06 * length);
  const double usable = length - 2 * margin;
  if (usable <= 0) return false;
  const int samples = std::clamp(static_cast<int>(usable), 2, params.max_samples_per_edge);
  const Eigen::Vector2d along = edge / length;
  Eigen::Vector2d outward_u(along.y(), -along.x());
  if (outward_u.dot(0.5 * (a_u + b_u) - centre_u) < 0) outward_u = -outward_u;

  std::vector<Eigen::Vector2d> points;
  points.reserve(samples);
  for (int i = 0; i < samples; ++i) {
    const double t = margin + usable * (i + 0.5) / samples;
    const Eigen::Vector2d q_u = a_u + t * along;
    const Eigen::Vector2d q_d = map.distort(q_u);
    Eigen::Vector2d normal_d = outward_u;
    if (map.distorted()) {
      // Local outward normal in the distorted image: the image of the undistorted normal.
      normal_d = (map.distort(q_u + outward_u) - map.distort(q_u - outward_u)).normalized();
    }
    double offset = 0;
    if (!locateStep(grey, q_d, normal_d, half_width, params.min_edge_contrast, offset)) continue;
    points.push_back(map.undistort(q_d + offset * normal_d));
  }
  if (static_cast<int>(points.size()) < params.min_samples_per_edge) return false;

  Eigen::Vector2d centroid, direction;
  if (!fitLine(points, centroid, direction)) return false;
  // One pass of outlier rejection: residuals beyond 3 robust sigmas (at least 0.3 px).
  std::vector<double> residuals;
  residuals.reserve(points.size());
  const Eigen::Vector2d normal(-direction.y(), direction.x());
  for (const auto& p : points) residuals.push_back(std::abs(normal.dot(p - centroid)));
  std::vector<double> sorted = residuals;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double threshold = std::max(0.3, 3 * 1.4826 * sorted[sorted.size() / 2]);
  std::vector<Eigen::Vector2d> inliers;
  inliers.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i)
    if (residuals[i] <= threshold) inliers.push_back(points[i]);
  if (static_cast<int>(inliers.size()) < params.min_samples_per_edge) return false;
  if (inliers.size() != points.size() && !fitLine(inliers, centroid, direction)) return false;

  const Eigen::Vector2d inlier_normal(-direction.y(), direction.x());
  double sum_r2 = 0, sum_t2 = 0, sum_lag1 = 0, previous = 0;
  for (size_t i = 0; i < inliers.size(); ++i) {
    const double r = inlier_normal.dot(inliers[i] - centroid);
    const double t = direction.dot(inliers[i] - centroid);
    sum_r2 += r * r;
    sum_t2 += t * t;
    if (i > 0) sum_lag1 += r * previous;
    previous = r;
  }
  const double n = static_cast<double>(inliers.size());
  const double sigma2 = std::max(sum_r2 / (n - 2), params.min_edge_sigma_px * params.min_edge_sigma_px);
  // Neighbouring edge points share pixels and interpolation error, so their residuals are correlated:
  // with lag-1 correlation rho the line carries the information of n (1 - rho) / (1 + rho)
  // independent points (AR(1) effective sample size).
  const double rho = std::clamp(sum_r2 > 0 ? sum_lag1 / sum_r2 : 0.0, 0.0, 0.9);
  const double inflation = (1 + rho) / (1 - rho);
  line.centroid = centroid;
  line.direction = direction;
  line.offset_variance = inflation * sigma2 / n;
  line.angle_variance = inflation * sigma2 / std::max(sum_t2, 1e-9);
  return true;
}

/// Intersection of two lines, each moved by `offset` along its normal and turned by `angle`.
bool intersect(const EdgeLine& l1, const EdgeLine& l2, const Eigen::Vector4d& perturbation, Eigen::Vector2d& x) {
  auto moved = [](const EdgeLine& l, double offset, double angle, Eigen::Vector2d& point, Eigen::Vector2d& dir) {
    const double c = std::cos(angle), s = std::sin(angle);
    dir = {c * l.direction.x() - s * l.direction.y(), s * l.direction.x() + c * l.direction.y()};
    point = l.centroid + offset * Eigen::Vector2d(-l.direction.y(), l.direction.x());
  };
  Eigen::Vector2d p1, d1, p2, d2;
  moved(l1, perturbation[0], perturbation[1], p1, d1);
  moved(l2, perturbation[2], perturbation[3], p2, d2);
  Eigen::Matrix2d A;
  A.col(0) = d1;
  A.col(1) = -d2;
  const double det = A.determinant();
  if (std::abs(det) < 1e-3) return false;  // edges within 0.06 degrees of parallel
  const Eigen::Vector2d ab = A.inverse() * (p2 - p1);
  x = p1 + ab[0] * d1;
  return true;
}

/// Corner at the intersection of `before` and `after`, with its covariance.
bool cornerOf(const EdgeLine& before, const EdgeLine& after, Eigen::Vector2d& corner, Eigen::Matrix2d& cov) {
  if (!intersect(before, after, Eigen::Vector4d::Zero(), corner)) return false;
  const Eigen::Vector4d steps(1e-3, 1e-5, 1e-3, 1e-5);
  Eigen::Matrix<double, 2, 4> J;
  for (int k = 0; k < 4; ++k) {
    Eigen::Vector4d delta = Eigen::Vector4d::Zero();
    delta[k] = steps[k];
    Eigen::Vector2d plus, minus;
    if (!intersect(before, after, delta, plus) || !intersect(before, after, -delta, minus)) return false;
    J.col(k) = (plus - minus) / (2 * steps[k]);
  }
  const Eigen::Vector4d variances(before.offset_variance, before.angle_variance, after.offset_variance,
                                  after.angle_variance);
  cov = J * variances.asDiagonal() * J.transpose();
  return true;
}

}  // namespace

RefinedQuad refineQuadCorners(const cv::Mat& grey, const geometry::CameraModel& camera,
                              const std::array<Eigen::Vector2d, 4>& initial_px,
                              const CornerRefinementParams& params) {
  RefinedQuad result;
  if (grey.empty() || grey.type() != CV_8UC1) {
    result.failure = "image must be 8-bit single-channel";
    return result;
  }
  const PixelMap map(camera);
  std::array<Eigen::Vector2d, 4> corners_u;
  for (int k = 0; k < 4; ++k) corners_u[k] = map.undistort(initial_px[k]);

  double min_edge = 1e9;
  for (int k = 0; k < 4; ++k) min_edge = std::min(min_edge, (corners_u[(k + 1) % 4] - corners_u[k]).norm());
  double half_width = std::min(params.search_half_width_px, params.max_search_fraction * min_edge);
  half_width = std::max(half_width, 1.0);

  std::array<Eigen::Matrix2d, 4> covariances_u;
  for (int pass = 0; pass < std::max(1, params.iterations); ++pass) {
    const Eigen::Vector2d centre_u = 0.25 * (corners_u[0] + corners_u[1] + corners_u[2] + corners_u[3]);
    std::array<EdgeLine, 4> lines;
    for (int k = 0; k < 4; ++k) {
      if (!refineEdge(grey, map, corners_u[k], corners_u[(k + 1) % 4], centre_u, half_width, params, lines[k])) {
        result.failure = "edge " + std::to_string(k) + " has too few usable samples";
        return result;
      }
    }
    for (int k = 0; k < 4; ++k) {
      if (!cornerOf(lines[(k + 3) % 4], lines[k], corners_u[k], covariances_u[k])) {
        result.failure = "edges " + std::to_string((k + 3) % 4) + " and " + std::to_string(k) + " are parallel";
        return result;
      }
      covariances_u[k] += params.corner_floor_sigma_px * params.corner_floor_sigma_px * Eigen::Matrix2d::Identity();
    }
    half_width = std::min(half_width, 1.5);
  }

  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d corner = map.distort(corners_u[k]);
    if (!((corner - initial_px[k]).norm() <= params.max_corner_shift_px)) {
      result.failure = "corner " + std::to_string(k) + " moved more than " +
                       std::to_string(params.max_corner_shift_px) + " px";
      return result;
    }
    const Eigen::Matrix2d J = map.distortJacobian(corners_u[k]);
    result.corners_px[k] = corner;
    result.corner_covariances_px2[k] = J * covariances_u[k] * J.transpose();
    result.undistorted_corners_px[k] = corners_u[k];
    result.undistorted_covariances_px2[k] = covariances_u[k];
  }
  result.ok = true;
  return result;
}

bool adoptCorners(const RefinedQuad& refined, const geometry::CameraModel& camera, double fallback_sigma_px,
                  TargetDetection& detection) {
  detection.refined = refined.ok;
  if (refined.ok) {
    detection.corners_px = refined.corners_px;
    detection.corner_covariances_px2 = refined.corner_covariances_px2;
    detection.undistorted_corners_px = refined.undistorted_corners_px;
    detection.undistorted_covariances_px2 = refined.undistorted_covariances_px2;
    return true;
  }
  detection.corner_covariances_px2.fill(fallback_sigma_px * fallback_sigma_px * Eigen::Matrix2d::Identity());
  fillUndistorted(camera, detection);
  return false;
}

}  // namespace daisy::vision
