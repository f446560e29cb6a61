#include "vision/camera_effects.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace daisy::vision {
namespace {

cv::Mat flat(int level) { return cv::Mat(480, 640, CV_8UC1, cv::Scalar(level)); }

double stddev(const cv::Mat& image) {
  cv::Scalar mean, sigma;
  cv::meanStdDev(image, mean, sigma);
  return sigma[0];
}

TEST(CameraEffects, ShotNoiseGrowsWithTheSquareRootOfTheLevel) {
  CameraEffects effects;
  effects.full_well_electrons = 2000;
  for (const int level : {32, 128}) {
    cv::Mat image = flat(level);
    applySensorNoise(image, effects, 1.0, 0.0, 11);
    // Poisson: variance I · 255 / full well, in grey levels (plus rounding's 1/12).
    const double expected = std::sqrt(level * 255.0 / 2000 + 1.0 / 12);
    EXPECT_NEAR(stddev(image), expected, 0.03 * expected) << level;
    EXPECT_NEAR(cv::mean(image)[0], level, 0.05) << level;
  }
}

TEST(CameraEffects, ReadNoiseAddsToShotNoise) {
  CameraEffects effects;
  effects.full_well_electrons = 2000;
  effects.read_noise = 3;
  cv::Mat image = flat(128);
  applySensorNoise(image, effects, 1.0, 0.0, 5);
  EXPECT_NEAR(stddev(image), std::sqrt(9 + 128 * 255.0 / 2000 + 1.0 / 12), 0.15);
}

TEST(CameraEffects, VignettingDarkensTheCornersAndNotTheCentre) {
  CameraEffects effects;
  effects.vignetting = 0.4;
  cv::Mat image = flat(200);
  applyOptics(image, effects, 1);
  EXPECT_NEAR(image.at<uchar>(240, 320), 200, 1);
  EXPECT_NEAR(image.at<uchar>(0, 0), 120, 1);
  EXPECT_NEAR(image.at<uchar>(479, 639), 120, 1);
}

TEST(CameraEffects, UnevenLightIsTheSameInEveryFrameOfAScene) {
  CameraEffects effects;
  effects.illumination_gradient = 0.3;
  cv::Mat a = flat(100), b = flat(100), other = flat(100);
  applyOptics(a, effects, 7);
  applyOptics(b, effects, 7);
  applyOptics(other, effects, 8);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(a, other, cv::NORM_INF), 5);
  double low, high;
  cv::minMaxLoc(a, &low, &high);
  EXPECT_GT(high - low, 30) << "±30 % of 100 across the image";
}

TEST(CameraEffects, DefocusSpreadsAnEdgeOverItsDiameter) {
  CameraEffects effects;
  effects.defocus_radius_px = 2.0;
  cv::Mat image = flat(20);
  image.colRange(320, 640).setTo(220);
  applyOptics(image, effects, 0);
  const uchar* row = image.ptr<uchar>(240);
  int blurred = 0;
  for (int x = 300; x < 340; ++x) blurred += row[x] > 25 && row[x] < 215;
  EXPECT_GE(blurred, 3);
  EXPECT_LE(blurred, 5);
  EXPECT_NEAR(cv::mean(image)[0], 120, 0.5) << "light is moved, not lost";
}

TEST(CameraEffects, JpegLosesDetailAndKeepsTheMean) {
  cv::Mat image(480, 640, CV_8UC1);
  cv::randu(image, 0, 255);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 1.5);
  const cv::Mat original = image.clone();
  CameraEffects effects;
  effects.jpeg_quality = 50;
  applyJpeg(image, effects);
  const double error = cv::norm(image, original, cv::NORM_L2) / std::sqrt(static_cast<double>(image.total()));
  EXPECT_GT(error, 0.5);
  EXPECT_LT(error, 10);
  EXPECT_NEAR(cv::mean(image)[0], cv::mean(original)[0], 1.0);
}

// A Bayer sensor keeps flat colour and flat grey as they are, and bends a sharp edge at the pixel scale: the
// demosaiced grey differs from the original only next to the edge.
TEST(CameraEffects, DemosaicingKeepsFlatAreasAndBendsEdges) {
  for (const auto method : {CameraEffects::Demosaicing::kBilinear, CameraEffects::Demosaicing::kEdgeAware}) {
    CameraEffects effects;
    effects.demosaicing = method;
    cv::Mat colour(40, 40, CV_8UC3, cv::Scalar(200, 100, 50));
    applyDemosaicing(colour, effects);
    ASSERT_EQ(colour.type(), CV_8UC3);
    const cv::Vec3b centre = colour.at<cv::Vec3b>(20, 20);
    EXPECT_NEAR(centre[0], 200, 1);
    EXPECT_NEAR(centre[1], 100, 1);
    EXPECT_NEAR(centre[2], 50, 1);

    cv::Mat grey(40, 40, CV_8UC1, cv::Scalar(30));
    cv::Mat(grey, cv::Rect(0, 0, 40, 20)).setTo(220);  // a horizontal edge between rows 19 and 20
    const cv::Mat original = grey.clone();
    applyDemosaicing(grey, effects);
    ASSERT_EQ(grey.type(), CV_8UC1);
    cv::Mat difference;
    cv::absdiff(grey, original, difference);
    EXPECT_EQ(cv::countNonZero(difference(cv::Rect(4, 4, 32, 12))), 0) << "flat above the edge";
    EXPECT_EQ(cv::countNonZero(difference(cv::Rect(4, 24, 32, 12))), 0) << "flat below the edge";
    EXPECT_GT(cv::countNonZero(difference(cv::Rect(4, 18, 32, 4))), 0) << "the edge is not left as it was";
  }
  CameraEffects none;
  cv::Mat grey(8, 8, CV_8UC1, cv::Scalar(7));
  applyDemosaicing(grey, none);
  EXPECT_EQ(grey.type(), CV_8UC1);
}

TEST(CameraEffects, RejectsValuesOutOfRange) {
  CameraEffects effects;
  effects.vignetting = 1.5;
  EXPECT_THROW(checkEffects(effects), std::invalid_argument);
  effects = {};
  effects.exposure_s = std::nan("");
  EXPECT_THROW(checkEffects(effects), std::invalid_argument);
  effects = {};
  effects.jpeg_quality = -1;
  EXPECT_THROW(checkEffects(effects), std::invalid_argument);
  EXPECT_NO_THROW(checkEffects({}));
}

}  // namespace
}  // namespace daisy::vision
