// refineQuadCorners: exact on clean edges, failure reasons, covariance that follows the noise.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "vision/corner_refinement.hpp"

namespace daisy::vision {
namespace {

geometry::CameraModel camera() {
  geometry::CameraModel c;
  c.width_px = 200;
  c.height_px = 200;
  c.fx = c.fy = 300;
  c.cx = 99.5;
  c.cy = 99.5;
  return c;
}

/// A dark square on a bright image, its edges anti-aliased by area (8x supersampling), with noise.
/// Returns the exact corners (OpenCV convention) of the square, clockwise from the top left.
std::array<Eigen::Vector2d, 4> drawSquare(cv::Mat& image, double noise_sigma, std::uint64_t seed) {
  constexpr int kScale = 8;
  const double x0 = 60.3, y0 = 55.7, x1 = 141.6, y1 = 137.2;  // corners at fractional pixels
  cv::Mat big(200 * kScale, 200 * kScale, CV_32F, cv::Scalar(220.0));
  const auto fine = [](double v) { return static_cast<int>(std::lround((v + 0.5) * kScale)); };
  big(cv::Rect(cv::Point(fine(x0), fine(y0)), cv::Point(fine(x1), fine(y1)))).setTo(cv::Scalar(30.0));
  cv::Mat small;
  cv::resize(big, small, cv::Size(200, 200), 0, 0, cv::INTER_AREA);
  cv::Mat noise(small.size(), CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, noise_sigma);
  small += noise;
  small.convertTo(image, CV_8U);
  // The rendered edge is where the fine grid put it: (fine(v) / kScale) - 0.5.
  const auto snapped = [&](double v) { return fine(v) / static_cast<double>(kScale) - 0.5; };
  return {Eigen::Vector2d(snapped(x0), snapped(y0)), Eigen::Vector2d(snapped(x1), snapped(y0)),
          Eigen::Vector2d(snapped(x1), snapped(y1)), Eigen::Vector2d(snapped(x0), snapped(y1))};
}

std::array<Eigen::Vector2d, 4> perturbed(std::array<Eigen::Vector2d, 4> corners) {
  const Eigen::Vector2d offsets[4] = {{0.8, -0.6}, {-0.7, 0.9}, {0.5, 0.7}, {-0.9, -0.4}};
  for (int k = 0; k < 4; ++k) corners[k] += offsets[k];
  return corners;
}

TEST(CornerRefinement, RecoversCornersOfACleanSquare) {
  cv::Mat image;
  const auto truth = drawSquare(image, 0.0, 1);
  const RefinedQuad refined = refineQuadCorners(image, camera(), perturbed(truth));
  ASSERT_TRUE(refined.ok) << refined.failure;
  for (int k = 0; k < 4; ++k) {
    EXPECT_LT((refined.corners_px[k] - truth[k]).norm(), 0.03) << k;
    EXPECT_EQ(refined.undistorted_corners_px[k], refined.corners_px[k]);
  }
}

TEST(CornerRefinement, CovarianceGrowsWithNoiseAndMatchesTheError) {
  double previous_trace = 0;
  for (double sigma : {1.0, 4.0, 12.0}) {
    double trace = 0, squared_error = 0;
    constexpr int kTrials = 40;
    for (int trial = 0; trial < kTrials; ++trial) {
      cv::Mat image;
      const auto truth = drawSquare(image, sigma, 100 + trial);
      const RefinedQuad refined = refineQuadCorners(image, camera(), perturbed(truth));
      ASSERT_TRUE(refined.ok) << refined.failure;
      for (int k = 0; k < 4; ++k) {
        trace += refined.corner_covariances_px2[k].trace() / (4 * kTrials);
        squared_error += (refined.corners_px[k] - truth[k]).squaredNorm() / (4 * kTrials);
      }
    }
    EXPECT_GT(trace, previous_trace) << sigma;
    // Predicted and measured mean squared corner errors within a factor of 3 of each other, where the
    // noise dominates (at sigma 1 the error on this exact square is below the covariance's floors).
    EXPECT_LT(squared_error, 3 * trace) << sigma;
    if (sigma > 2) {
      EXPECT_GT(squared_error, trace / 3) << sigma;
    }
    previous_trace = trace;
  }
}

TEST(CornerRefinement, FailsWithAReasonOnAFlatImage) {
  const cv::Mat flat(200, 200, CV_8UC1, cv::Scalar(128));
  const std::array<Eigen::Vector2d, 4> corners = {Eigen::Vector2d(60, 60), Eigen::Vector2d(140, 60),
                                                  Eigen::Vector2d(140, 140), Eigen::Vector2d(60, 140)};
  const RefinedQuad refined = refineQuadCorners(flat, camera(), corners);
  EXPECT_FALSE(refined.ok);
  EXPECT_EQ(refined.failure, "edge 0 has too few usable samples");
}

TEST(CornerRefinement, RejectsWrongImageType) {
  const cv::Mat colour(200, 200, CV_8UC3, cv::Scalar::all(128));
  const RefinedQuad refined = refineQuadCorners(colour, camera(), {});
  EXPECT_FALSE(refined.ok);
  EXPECT_EQ(refined.failure, "image must be 8-bit single-channel");
  EXPECT_FALSE(refineQuadCorners(cv::Mat(), camera(), {}).ok);
}

TEST(CornerRefinement, RejectsACornerThatWouldMoveTooFar) {
  cv::Mat image;
  auto corners = drawSquare(image, 0.0, 2);
  CornerRefinementParams params;
  params.max_corner_shift_px = 0.1;
  const RefinedQuad refined = refineQuadCorners(image, camera(), perturbed(corners), params);
  EXPECT_FALSE(refined.ok);
  EXPECT_EQ(refined.failure, "corner 0 moved more than 0.100000 px");
}

}  // namespace
}  // namespace daisy::vision
