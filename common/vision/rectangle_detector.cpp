#include "vision/rectangle_detector.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "scenario/scenario.hpp"

namespace daisy::vision {
namespace {

constexpr int kColourCount = 7;  // scenario::Colour

/// How far the plane-to-image map of a width_to_height : 1 rectangle with its corners at `normalized`
/// (undistorted normalized coordinates, in the target's corner order) is from K^-1 H = s [r1 r2 t] with
/// r1, r2 orthonormal: 0 for the right assignment of the target's sides to the image's.
double rectangleMisfit(const std::array<Eigen::Vector2d, 4>& normalized, double width_to_height) {
  const float a = static_cast<float>(width_to_height / 2);
  const std::array<cv::Point2f, 4> plane = {cv::Point2f(-a, 0.5f), cv::Point2f(a, 0.5f), cv::Point2f(a, -0.5f),
                                            cv::Point2f(-a, -0.5f)};
  std::array<cv::Point2f, 4> image;
  for (int k = 0; k < 4; ++k)
    image[k] = cv::Point2f(static_cast<float>(normalized[k].x()), static_cast<float>(normalized[k].y()));
  const cv::Mat H = cv::getPerspectiveTransform(plane.data(), image.data());
  const Eigen::Vector3d h1(H.at<double>(0, 0), H.at<double>(1, 0), H.at<double>(2, 0));
  const Eigen::Vector3d h2(H.at<double>(0, 1), H.at<double>(1, 1), H.at<double>(2, 1));
  const double n1 = h1.norm(), n2 = h2.norm();
  if (!(n1 > 0 && n2 > 0)) return 1e9;
  return std::abs(n1 - n2) / (n1 + n2) + std::abs(h1.dot(h2)) / (n1 * n2);
}

/// Clockwise (on screen, y down) order starting with a long side of the target: of the two ways to
/// assign the target's sides to the quadrilateral's, the one whose homography is a rotation with the
/// known aspect ratio (the image lengths mislead under strong perspective); of its two starts, the
/// one whose first edge points more to +x, then +y.
std::array<Eigen::Vector2d, 4> orderRectangle(std::array<Eigen::Vector2d, 4> c, const geometry::CameraModel& camera,
                                              double width_to_height) {
  double twice_area = 0;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d& a = c[k];
    const Eigen::Vector2d& b = c[(k + 1) % 4];
    twice_area += a.x() * b.y() - b.x() * a.y();
  }
  if (twice_area < 0) std::swap(c[1], c[3]);  // now clockwise on screen
  std::array<Eigen::Vector2d, 4> normalized;
  for (int k = 0; k < 4; ++k) normalized[k] = camera.normalize(c[k]);
  std::array<Eigen::Vector2d, 4> shifted = {normalized[1], normalized[2], normalized[3], normalized[0]};
  int start = rectangleMisfit(normalized, width_to_height) <= rectangleMisfit(shifted, width_to_height) ? 0 : 1;
  const Eigen::Vector2d first = c[(start + 1) % 4] - c[start];
  if (first.x() < 0 || (first.x() == 0 && first.y() < 0)) start += 2;
  std::array<Eigen::Vector2d, 4> out;
  for (int k = 0; k < 4; ++k) out[k] = c[(start + k) % 4];
  return out;
}

/// Corners of a blob's quadrilateral from lines fitted to its contour's four sides (the middle 70% of
/// each), which locates them far better than the polygon's vertices on a staircase contour. Returns
/// false when a side is too short or two sides are parallel.
bool fitQuadCorners(const std::vector<cv::Point>& contour, const std::vector<cv::Point>& quad,
                    std::array<Eigen::Vector2d, 4>& corners) {
  std::array<size_t, 4> index{};
  for (int k = 0; k < 4; ++k) {
    const auto it = std::find(contour.begin(), contour.end(), quad[k]);
    if (it == contour.end()) return false;
    index[k] = static_cast<size_t>(it - contour.begin());
  }
  std::array<cv::Vec4f, 4> lines;
  const size_t n = contour.size();
  for (int k = 0; k < 4; ++k) {
    const size_t begin = index[k], end = index[(k + 1) % 4];
    const size_t length = (end + n - begin) % n;
    const size_t skip = length * 15 / 100;
    if (length < 2 * skip + 3) return false;
    std::vector<cv::Point2f> side;
    for (size_t i = skip; i <= length - skip; ++i) side.emplace_back(contour[(begin + i) % n]);
    cv::fitLine(side, lines[k], cv::DIST_L2, 0, 0.01, 0.01);
  }
  for (int k = 0; k < 4; ++k) {
    const cv::Vec4f& a = lines[(k + 3) % 4];  // the side ending at corner k
    const cv::Vec4f& b = lines[k];            // the side starting at corner k
    Eigen::Matrix2d A;
    A << a[0], -b[0], a[1], -b[1];
    if (std::abs(A.determinant()) < 1e-3) return false;
    const Eigen::Vector2d ts = A.inverse() * Eigen::Vector2d(b[2] - a[2], b[3] - a[3]);
    corners[k] = {a[2] + ts[0] * a[0], a[3] + ts[0] * a[1]};
  }
  return true;
}

}  // namespace

std::vector<RectangleColour> defaultRectanglePalette() {
  std::vector<RectangleColour> palette;
  for (int i = 0; i < kColourCount; ++i)
    palette.push_back({i, scenario::colourRgb(static_cast<scenario::Colour>(i))});
  return palette;
}

RectangleDetector::RectangleDetector(RectangleDetectorParams params) : params_(std::move(params)) {
  for (const RectangleColour& colour : params_.palette) {
    cv::Mat bgr(1, 1, CV_8UC3, cv::Scalar(colour.rgb[2], colour.rgb[1], colour.rgb[0])), hsv;
    cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
    hues_.push_back(hsv.at<cv::Vec3b>(0, 0)[0]);
  }
}

DetectionResult RectangleDetector::detect(const cv::Mat& image, const geometry::CameraModel& camera) {
  DetectionResult result = checkDetectorInput(image, camera, {3});
  if (!result.ok()) return result;

  // Segmentation on a half-size copy: area averaging halves the noise and quarters the work.
  constexpr int kFactor = 2;
  cv::resize(image, small_, cv::Size(image.cols / kFactor, image.rows / kFactor), 0, 0, cv::INTER_AREA);
  cv::cvtColor(small_, hsv_, cv::COLOR_BGR2HSV);
  const int min_s = static_cast<int>(std::ceil(params_.min_saturation * 255));
  const int min_v = static_cast<int>(std::ceil(params_.min_value));
  const int hue_window = static_cast<int>(std::round(params_.max_hue_difference_deg / 2));  // 8-bit hue is deg / 2
  const double min_area_small = params_.min_area_px2 / (kFactor * kFactor);

  for (size_t c = 0; c < params_.palette.size(); ++c) {
    const int lo = hues_[c] - hue_window, hi = hues_[c] + hue_window;
    cv::inRange(hsv_, cv::Scalar(std::max(lo, 0), min_s, min_v), cv::Scalar(std::min(hi, 179), 255, 255), mask_);
    if (lo < 0 || hi > 179) {  // hue wraps at 180
      cv::Mat wrapped;
      const int wlo = lo < 0 ? lo + 180 : 0, whi = lo < 0 ? 179 : hi - 180;
      cv::inRange(hsv_, cv::Scalar(wlo, min_s, min_v), cv::Scalar(whi, 255, 255), wrapped);
      mask_ |= wrapped;
    }
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask_, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    for (const auto& contour : contours) {
      const double area = cv::contourArea(contour);
      if (area < min_area_small) continue;
      std::vector<cv::Point> quad;
      cv::approxPolyDP(contour, quad, 0.04 * cv::arcLength(contour, true), true);
      if (quad.size() != 4 || !cv::isContourConvex(quad)) continue;
      if (area < params_.min_fill * cv::contourArea(quad)) continue;

      TargetDetection d;
      d.family = TargetFamily::kRectangle;
      d.id = params_.palette[c].id;
      d.rotation_ambiguous = true;
      std::array<Eigen::Vector2d, 4> corners;
      if (!fitQuadCorners(contour, quad, corners))
        for (int k = 0; k < 4; ++k) corners[k] = {quad[k].x, quad[k].y};
      // The contour runs through the blob's boundary pixels, half a (small) pixel inside the edge.
      const Eigen::Vector2d centre = 0.25 * (corners[0] + corners[1] + corners[2] + corners[3]);
      for (auto& corner : corners) {
        corner += 0.7 * (corner - centre).normalized();
        corner = {kFactor * corner.x() + 0.5 * (kFactor - 1), kFactor * corner.y() + 0.5 * (kFactor - 1)};
      }
      d.corners_px = orderRectangle(corners, camera, params_.width_to_height);

      RefinedQuad refined;
      if (params_.refine) {
        const cv::Rect box = cv::boundingRect(quad);
        const cv::Rect roi = cv::Rect(box.x * kFactor - 8, box.y * kFactor - 8, box.width * kFactor + 16,
                                      box.height * kFactor + 16) &
                             cv::Rect(0, 0, image.cols, image.rows);
        // The rectangle's colour (inside, eroded) and its surroundings' (a band just outside).
        cv::Mat core = cv::Mat::zeros(small_.size(), CV_8U), band, grown;
        cv::fillConvexPoly(core, quad, cv::Scalar(255));
        cv::dilate(core, band, cv::Mat(), cv::Point(-1, -1), 5);
        cv::dilate(core, grown, cv::Mat(), cv::Point(-1, -1), 2);
        cv::erode(core, core, cv::Mat(), cv::Point(-1, -1), 2);
        band -= grown;
        const cv::Scalar inside_bgr = cv::mean(small_, core);
        d.quality = cv::norm(cv::mean(small_, band) - inside_bgr);
        // One channel in which the rectangle is dark and its surroundings bright: each pixel's colour
        // distance from the rectangle's. A pixel covering the fraction f of the rectangle is
        // f * inside + (1 - f) * outside, at distance (1 - f) |outside - inside|: linear in the coverage
        // whatever the colour outside, as the edge location needs. Scaled by 1/2 so that the largest
        // distance (441) stays below 255.
        image(roi).convertTo(colour_f_, CV_32FC3);
        colour_f_ -= inside_bgr;
        cv::multiply(colour_f_, colour_f_, colour_f_);
        cv::transform(colour_f_, distance_f_, cv::Matx13f(1, 1, 1));
        cv::sqrt(distance_f_, distance_f_);
        contrast_.create(image.size(), CV_8UC1);
        contrast_.setTo(cv::Scalar(0));
        cv::Mat target = contrast_(roi);
        distance_f_.convertTo(target, CV_8U, 0.5, 10.0);
        refined = refineQuadCorners(contrast_, camera, d.corners_px, params_.refinement);
      }
      if (!adoptCorners(refined, camera, params_.fallback_sigma_px, d) && params_.refine && params_.drop_unrefined)
        continue;
      result.detections.push_back(d);
    }
  }
  std::stable_sort(result.detections.begin(), result.detections.end(),
                   [](const TargetDetection& a, const TargetDetection& b) { return a.id < b.id; });
  return result;
}

}  // namespace daisy::vision
