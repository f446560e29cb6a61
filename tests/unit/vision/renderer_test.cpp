#include "vision/renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "scenario/loader.hpp"
#include "scenario/truth.hpp"

namespace daisy::vision {
namespace {

using geometry::CameraModel;
using geometry::Pose;
using scenario::Target;

CameraModel vga() {
  CameraModel c;
  c.width_px = 640;
  c.height_px = 480;
  c.fx = c.fy = 600;
  c.cx = 319.5;
  c.cy = 239.5;
  return c;
}

/// A target at p_C facing a camera with T_G_C = identity: rotated by `roll` in its plane, then tilted
/// by `tilt_x`, `tilt_y` about the camera's axes (perspective).
Target facingTarget(const Eigen::Vector3d& p_C, double size_m, double roll = 0, double tilt_x = 0,
                    double tilt_y = 0, int code = 0) {
  Target t;
  t.id = "tag" + std::to_string(code);
  t.family = scenario::TargetFamily::kAprilTag36h11;
  t.code = code;
  t.width_m = t.height_m = size_m;
  t.T_G_T = Pose::Identity();
  t.T_G_T.translation() = p_C;
  t.T_G_T.linear() =
      (Eigen::AngleAxisd(tilt_y, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(tilt_x, Eigen::Vector3d::UnitX()) *
       Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()))
          .toRotationMatrix();
  return t;
}

Target rectangle(const Eigen::Vector3d& p_C, scenario::Colour colour) {
  Target t = facingTarget(p_C, 0.2);
  t.id = "rect";
  t.family = scenario::TargetFamily::kRectangle;
  t.code = -1;
  t.colour = colour;
  t.height_m = 0.1;
  return t;
}

/// Area and centroid (pixels) of the exact image of the square [-h, h]^2 of `target`'s plane,
/// from a dense polygon of its projected boundary (distortion bends the edges).
struct Moments {
  double area = 0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
};

Moments exactMoments(const CameraModel& camera, const Pose& T_C_T, double h) {
  std::vector<Eigen::Vector2d> polygon;
  const Eigen::Vector2d corners[4] = {{-h, h}, {h, h}, {h, -h}, {-h, -h}};
  constexpr int kSamples = 256;
  for (int e = 0; e < 4; ++e)
    for (int s = 0; s < kSamples; ++s) {
      const double a = static_cast<double>(s) / kSamples;
      const Eigen::Vector2d q = (1 - a) * corners[e] + a * corners[(e + 1) % 4];
      const Eigen::Vector3d p_C = T_C_T * Eigen::Vector3d(q.x(), q.y(), 0);
      polygon.push_back(*camera.project(p_C));
    }
  Moments m;
  double cx = 0, cy = 0;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d& p = polygon[i];
    const Eigen::Vector2d& q = polygon[(i + 1) % polygon.size()];
    const double cross = p.x() * q.y() - q.x() * p.y();
    m.area += cross / 2;
    cx += (p.x() + q.x()) * cross;
    cy += (p.y() + q.y()) * cross;
  }
  m.centroid = Eigen::Vector2d(cx, cy) / (6 * m.area);
  m.area = std::abs(m.area);
  return m;
}

/// Coverage-weighted area and centroid of the tag's whole printed square (quiet zone included): the
/// tag is rendered uniformly at two levels over the same background, so the difference of the two
/// images is coverage * (level difference) whatever the background. Pixel (u, v) is at (u, v).
Moments renderedMoments(const CameraModel& camera, const Target& target, RenderOptions options) {
  options.white_level = options.black_level = 250;
  Renderer bright({target}, options);
  options.white_level = options.black_level = 150;
  Renderer dark({target}, options);
  cv::Mat a, b;
  bright.render(camera, Pose::Identity()).image.convertTo(a, CV_64F);
  dark.render(camera, Pose::Identity()).image.convertTo(b, CV_64F);
  const cv::Mat coverage = (a - b) / 100.0;
  Moments m;
  double sx = 0, sy = 0;
  for (int v = 0; v < coverage.rows; ++v)
    for (int u = 0; u < coverage.cols; ++u) {
      const double alpha = coverage.at<double>(v, u);
      m.area += alpha;
      sx += alpha * u;
      sy += alpha * v;
    }
  m.centroid = Eigen::Vector2d(sx, sy) / m.area;
  return m;
}

void expectMomentsMatch(const CameraModel& camera, const Target& target, const RenderOptions& options,
                        double centroid_tolerance_px) {
  const Moments rendered = renderedMoments(camera, target, options);
  const double h = target.width_m / 2 * (8.0 + 2 * options.quiet_zone_cells) / 8.0;
  const Moments exact = exactMoments(camera, target.T_G_T, h);
  EXPECT_NEAR(rendered.area / exact.area, 1.0, 2e-3)
      << "rendered " << rendered.area << " exact " << exact.area;
  EXPECT_NEAR(rendered.centroid.x(), exact.centroid.x(), centroid_tolerance_px);
  EXPECT_NEAR(rendered.centroid.y(), exact.centroid.y(), centroid_tolerance_px);
}

TEST(Renderer, CoverageMatchesExactProjectionFrontoParallel) {
  // Edges along the pixel axes at fractional positions: the hardest case for point sub-samples. The
  // default 16-sample lattice resolves such an edge to 1/16 px (bias at most 1/32 px); 64 samples to
  // 1/64 px.
  const Target target = facingTarget({0.0123, -0.0371, 1.5}, 0.2);
  expectMomentsMatch(vga(), target, RenderOptions{}, 1.0 / 32);
  RenderOptions fine;
  fine.supersampling = 8;
  expectMomentsMatch(vga(), target, fine, 1.0 / 128);
}

TEST(Renderer, CoverageMatchesExactProjectionInPerspective) {
  expectMomentsMatch(vga(), facingTarget({-0.1, 0.05, 1.2}, 0.2, 0.3, 0.5, -0.4), RenderOptions{}, 0.01);
}

TEST(Renderer, CoverageMatchesExactProjectionWithDistortion) {
  CameraModel camera = vga();
  camera.distortion = {-0.25, 0.08, 0.001, -0.0005, 0};
  // Near the image corner, where distortion moves the tag by many pixels.
  const Target target = facingTarget({-0.55, -0.4, 1.5}, 0.15, 0.2, 0.2, 0.1);
  expectMomentsMatch(camera, target, RenderOptions{}, 0.02);
  // The undistorted projection is far off there: the test can tell the two apart.
  const Moments undistorted = exactMoments(vga(), target.T_G_T, 0.15 / 2 * 10 / 8);
  const Moments rendered = renderedMoments(camera, target, RenderOptions{});
  EXPECT_GT((undistorted.centroid - rendered.centroid).norm(), 5.0);
}

TEST(Renderer, BlurKeepsCoverageCentroid) {
  RenderOptions options;
  options.blur_sigma_px = 1.5;
  expectMomentsMatch(vga(), facingTarget({0.05, 0.02, 1.5}, 0.2, 0.4, 0.3), options, 0.02);
}

TEST(Renderer, ArucoDecodesTagsAtTheTruthCornersInOrder) {
  const std::vector<Target> targets = {facingTarget({-0.25, -0.12, 1.6}, 0.18, 0.0, 0.0, 0.0, 0),
                                       facingTarget({0.25, -0.12, 1.6}, 0.18, 0.7, 0.3, 0.0, 17),
                                       facingTarget({0.0, 0.2, 1.6}, 0.18, -2.0, 0.0, 0.5, 586)};
  Renderer renderer(targets);
  const RenderedFrame frame = renderer.render(vga(), Pose::Identity());
  ASSERT_EQ(frame.targets.size(), 3u);
  std::vector<int> ids;
  std::vector<std::vector<cv::Point2f>> corners;
  auto parameters = cv::aruco::DetectorParameters::create();
  parameters->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  cv::aruco::detectMarkers(frame.image, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11),
                           corners, ids, parameters);
  ASSERT_EQ(ids.size(), 3u);
  for (const RenderedTarget& truth : frame.targets) {
    EXPECT_TRUE(truth.fully_visible);
    const auto it = std::find(ids.begin(), ids.end(), truth.code);
    ASSERT_NE(it, ids.end()) << "code " << truth.code << " not decoded";
    const auto& found = corners[static_cast<std::size_t>(it - ids.begin())];
    for (std::size_t i = 0; i < 4; ++i) {
      // aruco's own sub-pixel refinement is off by up to ~0.4 px on tilted tags; the renderer's accuracy
      // is what the coverage tests above measure. This test checks bitmap, code and corner order.
      EXPECT_NEAR(found[i].x, truth.corners_px[i].x(), 0.5) << "code " << truth.code << " corner " << i;
      EXPECT_NEAR(found[i].y, truth.corners_px[i].y(), 0.5) << "code " << truth.code << " corner " << i;
    }
  }
}

TEST(Renderer, TruthCornersAreTheExactProjections) {
  const Target target = facingTarget({0.1, 0.0, 1.3}, 0.2, 0.3, 0.2, 0.1);
  Renderer renderer({target});
  const RenderedFrame frame = renderer.render(vga(), Pose::Identity());
  ASSERT_EQ(frame.targets.size(), 1u);
  const auto s = scenario::targetCornersInTarget(target);
  for (std::size_t i = 0; i < 4; ++i) {
    const Eigen::Vector2d expected = *vga().project(target.T_G_T * s[i]);
    EXPECT_NEAR((frame.targets[0].corners_px[i] - expected).norm(), 0.0, 1e-9);
    EXPECT_TRUE(frame.targets[0].corner_visible[i]);
  }
  EXPECT_EQ(frame.targets[0].target_id, "tag0");
  EXPECT_GT(frame.targets[0].min_side_px, 80.0);
}

TEST(Renderer, SameFrameSeedGivesSameImage) {
  RenderOptions options;
  options.intensity_sigma = 3;
  Renderer renderer({facingTarget({0, 0, 1.5}, 0.2)}, options);
  const cv::Mat a = renderer.render(vga(), Pose::Identity(), 11).image;
  const cv::Mat b = renderer.render(vga(), Pose::Identity(), 11).image;
  const cv::Mat c = renderer.render(vga(), Pose::Identity(), 12).image;
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0.0);
}

/// Noise of a frame: noisy minus clean, over pixels far from saturation.
std::vector<double> noiseSamples(double sigma, std::uint64_t frame_seed, PixelFormat format) {
  RenderOptions options;
  options.format = format;
  Renderer clean({facingTarget({0, 0, 1.5}, 0.2)}, options);
  options.intensity_sigma = sigma;
  Renderer noisy({facingTarget({0, 0, 1.5}, 0.2)}, options);
  const cv::Mat a = clean.render(vga(), Pose::Identity(), frame_seed).image.reshape(1);
  const cv::Mat b = noisy.render(vga(), Pose::Identity(), frame_seed).image.reshape(1);
  std::vector<double> samples;
  for (int v = 0; v < a.rows; ++v)
    for (int u = 0; u < a.cols; ++u) {
      const int clean_value = a.at<uchar>(v, u);
      if (clean_value > 40 && clean_value < 215) samples.push_back(b.at<uchar>(v, u) - clean_value);
    }
  return samples;
}

TEST(Renderer, NoiseHasRequestedSigmaAndIsUncorrelated) {
  for (PixelFormat format : {PixelFormat::kGrey8, PixelFormat::kBgr8}) {
    const std::vector<double> n = noiseSamples(5.0, 3, format);
    ASSERT_GT(n.size(), 100000u);
    double mean = 0, var = 0, lag = 0;
    for (double x : n) mean += x;
    mean /= n.size();
    for (std::size_t i = 0; i < n.size(); ++i) {
      var += (n[i] - mean) * (n[i] - mean);
      if (i + 1 < n.size()) lag += (n[i] - mean) * (n[i + 1] - mean);
    }
    var /= n.size();
    lag /= (n.size() - 1) * var;
    EXPECT_NEAR(mean, 0.0, 0.05);
    // Rounding to 8 bits adds 1/12 grey level^2 of variance.
    EXPECT_NEAR(std::sqrt(var), std::sqrt(25.0 + 1.0 / 12), 0.1);
    EXPECT_LT(std::abs(lag), 0.02);
  }
}

TEST(Renderer, NoiseDiffersBetweenFrames) {
  const std::vector<double> a = noiseSamples(3.0, 1, PixelFormat::kGrey8);
  const std::vector<double> b = noiseSamples(3.0, 2, PixelFormat::kGrey8);
  ASSERT_EQ(a.size(), b.size());
  double ab = 0, aa = 0, bb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ab += a[i] * b[i];
    aa += a[i] * a[i];
    bb += b[i] * b[i];
  }
  EXPECT_LT(std::abs(ab / std::sqrt(aa * bb)), 0.02);
}

TEST(Renderer, ExposureScalesIntensities) {
  RenderOptions options;
  Renderer reference({facingTarget({0, 0, 1.5}, 0.2)}, options);
  options.exposure_gain = 0.6;
  options.exposure_offset = 10;
  Renderer exposed({facingTarget({0, 0, 1.5}, 0.2)}, options);
  cv::Mat a, b;
  reference.render(vga(), Pose::Identity()).image.convertTo(a, CV_64F);
  exposed.render(vga(), Pose::Identity()).image.convertTo(b, CV_64F);
  EXPECT_LE(cv::norm(b, a * 0.6 + 10, cv::NORM_INF), 0.5 + 1e-9);
  // With noise too: the same mapping on average.
  options.intensity_sigma = 2;
  Renderer noisy({facingTarget({0, 0, 1.5}, 0.2)}, options);
  cv::Mat c;
  noisy.render(vga(), Pose::Identity()).image.convertTo(c, CV_64F);
  EXPECT_NEAR(cv::mean(c - (a * 0.6 + 10))[0], 0.0, 0.05);
}

TEST(Renderer, BlurSmoothsTheImage) {
  RenderOptions options;
  Renderer sharp({facingTarget({0, 0, 1.5}, 0.2)}, options);
  options.blur_sigma_px = 2.0;
  Renderer blurred({facingTarget({0, 0, 1.5}, 0.2)}, options);
  const cv::Mat a = sharp.render(vga(), Pose::Identity()).image;
  const cv::Mat b = blurred.render(vga(), Pose::Identity()).image;
  cv::Mat gradient_a, gradient_b;
  cv::Sobel(a, gradient_a, CV_32F, 1, 0);
  cv::Sobel(b, gradient_b, CV_32F, 1, 0);
  double max_a = 0, max_b = 0;
  cv::minMaxLoc(cv::abs(gradient_a), nullptr, &max_a);
  cv::minMaxLoc(cv::abs(gradient_b), nullptr, &max_b);
  EXPECT_LT(max_b, 0.5 * max_a);
  EXPECT_NEAR(cv::mean(a)[0], cv::mean(b)[0], 0.5);
}

TEST(Renderer, RendersRectanglesInTheirColour) {
  RenderOptions options;
  options.format = PixelFormat::kBgr8;
  Renderer renderer({rectangle({0, 0, 1.5}, scenario::Colour::kRed)}, options);
  const RenderedFrame frame = renderer.render(vga(), Pose::Identity());
  ASSERT_EQ(frame.image.type(), CV_8UC3);
  ASSERT_EQ(frame.targets.size(), 1u);
  EXPECT_EQ(frame.targets[0].family, scenario::TargetFamily::kRectangle);
  EXPECT_EQ(frame.targets[0].code, -1);
  EXPECT_EQ(frame.targets[0].colour, scenario::Colour::kRed);
  const auto rgb = scenario::colourRgb(scenario::Colour::kRed);
  const cv::Vec3b centre = frame.image.at<cv::Vec3b>(240, 320);
  EXPECT_EQ(centre, cv::Vec3b(rgb[2], rgb[1], rgb[0]));  // stored B, G, R
  // Width 0.2 m at 1.5 m: 80 px wide, 40 px high; the corner quadrilateral says so.
  EXPECT_NEAR((frame.targets[0].corners_px[1] - frame.targets[0].corners_px[0]).norm(), 80.0, 1e-9);
  EXPECT_NEAR(frame.targets[0].min_side_px, 40.0, 1e-9);
  options.format = PixelFormat::kGrey8;
  Renderer grey({rectangle({0, 0, 1.5}, scenario::Colour::kRed)}, options);
  EXPECT_NEAR(grey.render(vga(), Pose::Identity()).image.at<uchar>(240, 320),
              0.299 * rgb[0] + 0.587 * rgb[1] + 0.114 * rgb[2], 0.5);
}

TEST(Renderer, PixelCentresAreAtIntegerCoordinates) {
  // 0.2 m x 0.1 m at 1.5 m with cx = 319.5, cy = 239.5: edges at x = 279.5, 359.5 and y = 219.5, 259.5,
  // exactly between pixels. Pixels 280..359 x 220..259 are all rectangle; their neighbours none of it.
  RenderOptions options;
  options.format = PixelFormat::kBgr8;
  Renderer renderer({rectangle({0, 0, 1.5}, scenario::Colour::kRed)}, options);
  Renderer empty(std::vector<Target>{}, options);
  const cv::Mat image = renderer.render(vga(), Pose::Identity()).image;
  const cv::Mat background = empty.render(vga(), Pose::Identity()).image;
  const auto rgb = scenario::colourRgb(scenario::Colour::kRed);
  const cv::Vec3b red(rgb[2], rgb[1], rgb[0]);
  for (int v = 215; v < 265; ++v)
    for (int u = 275; u < 365; ++u) {
      const bool inside = u >= 280 && u <= 359 && v >= 220 && v <= 259;
      ASSERT_EQ(image.at<cv::Vec3b>(v, u), inside ? red : background.at<cv::Vec3b>(v, u)) << u << ", " << v;
    }
}

TEST(Renderer, TagCellsHavePrintedLevels) {
  RenderOptions options;
  Renderer renderer({facingTarget({0, 0, 1.0}, 0.24)}, options);  // 144 px: 18 px cells
  const cv::Mat image = renderer.render(vga(), Pose::Identity()).image;
  // The black border cell and the white quiet zone, at their cell centres on the top row.
  const double cell = 18.0, left = 319.5 - 72, top = 239.5 - 72;
  EXPECT_EQ(image.at<uchar>(static_cast<int>(top + cell / 2), static_cast<int>(left + cell / 2)), 25);
  EXPECT_EQ(image.at<uchar>(static_cast<int>(top - cell / 2), static_cast<int>(left + cell / 2)), 230);
}

TEST(Renderer, BorderOcclusionCoversBandsAndHidesCorners) {
  RenderOptions options;
  options.occlusion.left_px = 150;
  options.occlusion.level = 40;
  // A tag straddling the band's inner edge at x = 149.5: its left corners are under the occluder.
  Renderer renderer({facingTarget({-0.35, 0, 1.5}, 0.2)}, options);  // x from 139.5 to 219.5
  const RenderedFrame frame = renderer.render(vga(), Pose::Identity());
  ASSERT_EQ(frame.targets.size(), 1u);
  const RenderedTarget& t = frame.targets[0];
  EXPECT_FALSE(t.fully_visible);
  EXPECT_FALSE(t.corner_visible[0]);
  EXPECT_TRUE(t.corner_visible[1]);
  EXPECT_TRUE(t.corner_visible[2]);
  EXPECT_FALSE(t.corner_visible[3]);
  for (int v = 0; v < 480; v += 7)
    for (int u = 0; u < 150; u += 7) ASSERT_EQ(frame.image.at<uchar>(v, u), 40);
  EXPECT_NE(frame.image.at<uchar>(240, 150), 40);
}

TEST(Renderer, TargetCutByImageBorderIsDrawnAndFlagged) {
  // 1.5 m to the right at 1.5 m is 600 px from the centre: the tag spans x in [869.5, 969.5]: out.
  Renderer renderer({facingTarget({1.5, 0.0, 1.5}, 0.2)});
  EXPECT_TRUE(renderer.render(vga(), Pose::Identity()).targets.empty());
  Renderer cut({facingTarget({0.8, 0.0, 1.5}, 0.2)});  // centre x = 639.5: the right edge cuts it
  const RenderedFrame frame = cut.render(vga(), Pose::Identity());
  ASSERT_EQ(frame.targets.size(), 1u);
  const RenderedTarget& t = frame.targets[0];
  EXPECT_FALSE(t.fully_visible);
  EXPECT_TRUE(t.corner_visible[0]);
  EXPECT_FALSE(t.corner_visible[1]);
  EXPECT_FALSE(t.corner_visible[2]);
  EXPECT_TRUE(t.corner_visible[3]);
  EXPECT_EQ(frame.image.at<uchar>(240 - 38, 639), 25);  // the black border reaches the image edge
}

TEST(Renderer, NearerTargetHidesTheOneBehind) {
  // A large far tag and a small near one in front of its top-left corner, listed near first: the
  // far one must still be drawn first.
  const Target near_tag = facingTarget({-0.1, -0.1, 1.0}, 0.1, 0, 0, 0, 1);  // centre (259.5, 179.5)
  const Target far_tag = facingTarget({0, 0, 2.0}, 0.4, 0, 0, 0, 2);  // 120 px, corner 0 (259.5, 179.5)
  Renderer renderer({near_tag, far_tag});
  const RenderedFrame frame = renderer.render(vga(), Pose::Identity());
  ASSERT_EQ(frame.targets.size(), 2u);
  EXPECT_EQ(frame.targets[0].target_id, "tag1");
  EXPECT_TRUE(frame.targets[0].fully_visible);
  EXPECT_FALSE(frame.targets[1].fully_visible);
  EXPECT_FALSE(frame.targets[1].corner_visible[0]);
  EXPECT_TRUE(frame.targets[1].corner_visible[2]);
  // The near tag's white quiet zone (cell 7.5 px) covers the far tag's black corner cell.
  EXPECT_EQ(frame.image.at<uchar>(179 - 33, 259 - 33), 230);
  Renderer far_only({far_tag});
  EXPECT_EQ(far_only.render(vga(), Pose::Identity()).image.at<uchar>(182, 262), 25);
  EXPECT_NE(frame.image.at<uchar>(182, 262), 25);
}

TEST(Renderer, SkipsTargetsBehindOrSeenFromTheBack) {
  Target behind = facingTarget({0, 0, -1.5}, 0.2);
  Target back = facingTarget({0, 0, 1.5}, 0.2);
  back.T_G_T.linear() = Eigen::Matrix3d::Identity();  // printed face points away from the camera
  Renderer empty(std::vector<Target>{});
  Renderer renderer({behind, back});
  const RenderedFrame frame = renderer.render(vga(), Pose::Identity());
  EXPECT_TRUE(frame.targets.empty());
  EXPECT_EQ(cv::norm(frame.image, empty.render(vga(), Pose::Identity()).image, cv::NORM_INF), 0.0);
}

TEST(Renderer, BackgroundIsTexturedAndMovesWithTheCamera) {
  for (BackgroundKind kind : {BackgroundKind::kCeiling, BackgroundKind::kSky}) {
    RenderOptions options;
    options.background = kind;
    Renderer renderer(std::vector<Target>{}, options);
    const cv::Mat a = renderer.render(vga(), Pose::Identity()).image;
    cv::Scalar mean, stddev;
    cv::meanStdDev(a, mean, stddev);
    EXPECT_GT(stddev[0], 8.0);
    EXPECT_GT(mean[0], 100.0);
    // 0.1 m to the camera's right moves the texture 20 px left (f = 600 px, nominal distance 3 m).
    Pose moved = Pose::Identity();
    moved.translation() = Eigen::Vector3d(0.1, 0, 0);
    const cv::Mat b = renderer.render(vga(), moved).image;
    EXPECT_EQ(cv::norm(a(cv::Rect(20, 0, 620, 480)), b(cv::Rect(0, 0, 620, 480)), cv::NORM_INF), 0.0);
    EXPECT_GT(cv::norm(a, b, cv::NORM_INF), 0.0);
  }
}

TEST(Renderer, SetTargetsMovesTheTruth) {
  Renderer renderer({facingTarget({0, 0, 1.5}, 0.2)});
  const Eigen::Vector2d before = renderer.render(vga(), Pose::Identity()).targets.at(0).corners_px[0];
  renderer.setTargets({facingTarget({0.05, 0, 1.5}, 0.2)});  // 20 px to the right
  const Eigen::Vector2d after = renderer.render(vga(), Pose::Identity()).targets.at(0).corners_px[0];
  EXPECT_NEAR(after.x() - before.x(), 20.0, 1e-9);
  EXPECT_NEAR(after.y() - before.y(), 0.0, 1e-9);
  Target bad = facingTarget({0, 0, 1.5}, 0.2);
  bad.code = -2;
  EXPECT_THROW(renderer.setTargets({bad}), std::invalid_argument);
  EXPECT_EQ(renderer.targets().size(), 1u);  // unchanged after a refused call
}

TEST(Renderer, RejectsInvalidCameraOptionsAndTargets) {
  Renderer renderer({facingTarget({0, 0, 1.5}, 0.2)});
  CameraModel nan_camera = vga();
  nan_camera.fx = std::nan("");
  EXPECT_THROW(renderer.render(nan_camera, Pose::Identity()), std::invalid_argument);
  CameraModel empty_camera = vga();
  empty_camera.width_px = 0;
  EXPECT_THROW(renderer.render(empty_camera, Pose::Identity()), std::invalid_argument);
  RenderOptions options;
  options.intensity_sigma = -1;
  EXPECT_THROW(renderer.setOptions(options), std::invalid_argument);
  options = RenderOptions{};
  options.supersampling = 0;
  EXPECT_THROW(Renderer({}, options), std::invalid_argument);
  Target bad_code = facingTarget({0, 0, 1.5}, 0.2);
  bad_code.code = 587;
  EXPECT_THROW(Renderer({bad_code}), std::invalid_argument);
  Target no_size = facingTarget({0, 0, 1.5}, 0.2);
  no_size.width_m = 0;
  EXPECT_THROW(Renderer({no_size}), std::invalid_argument);
}

TEST(Renderer, RendersScenarioCamerasWithTheirTruth) {
  const auto loaded = scenario::loadScenario(DAISY_SCENARIO_DIR "/aisle-a.json");
  ASSERT_TRUE(loaded.ok()) << loaded.message();
  const scenario::Scenario& s = *loaded.scenario;
  Renderer renderer(s.targets, renderOptionsFrom(s.noise));
  EXPECT_DOUBLE_EQ(renderer.options().intensity_sigma, s.noise.intensity_sigma);
  const scenario::Vehicle& vehicle = s.vehicles[0];
  const double t = 2.0;
  const scenario::Truth truth = scenario::truthAt(s, t);
  for (std::size_t c = 0; c < vehicle.cameras.size(); ++c) {
    const RenderedFrame frame = renderer.render(vehicle, vehicle.cameras[c], t);
    EXPECT_TRUE(frame.T_G_C.isApprox(scenario::cameraPoseAt(vehicle, vehicle.cameras[c], t)));
    const scenario::CameraTruth& camera_truth = truth.vehicles[0].cameras[c];
    ASSERT_EQ(frame.targets.size(), camera_truth.targets.size());
    ASSERT_FALSE(frame.targets.empty());
    for (std::size_t i = 0; i < frame.targets.size(); ++i) {
      EXPECT_EQ(frame.targets[i].target_id, camera_truth.targets[i].target_id);
      for (std::size_t k = 0; k < 4; ++k)
        EXPECT_TRUE(frame.targets[i].corners_px[k].isApprox(camera_truth.targets[i].corners_px[k]));
    }
    // Replays are identical; another instant has other noise.
    EXPECT_EQ(cv::norm(frame.image, renderer.render(vehicle, vehicle.cameras[c], t).image, cv::NORM_INF),
              0.0);
  }
}

}  // namespace
}  // namespace daisy::vision

namespace daisy::vision {
namespace {

/// Pixels of row `y` between the tag's black and white (edges, and what blur spreads them over).
int edgePixels(const cv::Mat& image, int y) {
  int count = 0;
  const uchar* row = image.ptr<uchar>(y);
  for (int x = 0; x < image.cols; ++x) count += row[x] > 60 && row[x] < 180;
  return count;
}

TEST(Renderer, MotionBlurSpreadsEdgesAlongTheMotionAndKeepsTheTruthOfTheMiddle) {
  // A camera looking up from a vehicle driving at 2 m/s along x under a tag 1.5 m up: a 10 ms exposure
  // moves the image 8 px.
  scenario::Vehicle vehicle;
  vehicle.id = "wmr";
  scenario::Camera camera;
  camera.id = "up";
  camera.rate_hz = 10;
  camera.intrinsics = vga();
  vehicle.cameras.push_back(camera);
  for (const double t : {0.0, 1.0}) {
    scenario::Waypoint w;
    w.t_s = t;
    w.position_G = Eigen::Vector3d(2.0 * (t - 0.5), 0, 0);
    w.yaw_rad = 0;
    vehicle.trajectory.push_back(w);
  }
  RenderOptions sharp;
  RenderOptions blurred = sharp;
  blurred.effects.exposure_s = 0.01;
  const std::vector<Target> targets{facingTarget({0, 0, 1.5}, 0.3)};
  const RenderedFrame a = Renderer(targets, sharp).render(vehicle, camera, 0.5);
  const RenderedFrame b = Renderer(targets, blurred).render(vehicle, camera, 0.5);
  ASSERT_EQ(a.targets.size(), 1u);
  ASSERT_EQ(b.targets.size(), 1u);
  for (int i = 0; i < 4; ++i) EXPECT_LT((a.targets[0].corners_px[i] - b.targets[0].corners_px[i]).norm(), 1e-9);
  const int y = static_cast<int>(std::lround(0.5 * (a.targets[0].corners_px[0].y() + a.targets[0].corners_px[3].y())));
  EXPECT_GT(edgePixels(b.image, y), edgePixels(a.image, y) + 8) << "vertical edges spread along x";
}

}  // namespace
}  // namespace daisy::vision
