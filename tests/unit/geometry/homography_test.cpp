#include "geometry/homography.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "test_scenes.hpp"

namespace daisy::geometry {
namespace {

using testing::uniform;

Eigen::Matrix3d randomHomography(std::mt19937& rng) {
  Eigen::Matrix3d G = Eigen::Matrix3d::Identity();
  G += 0.3 * Eigen::Matrix3d::Random();
  // Perspective terms small enough that every point of a 640x480 image stays on one side of infinity.
  G(2, 0) = uniform(rng, -5e-4, 5e-4);
  G(2, 1) = uniform(rng, -5e-4, 5e-4);
  G(2, 2) = 1;
  G.col(2).head<2>() << uniform(rng, -50, 50), uniform(rng, -50, 50);
  return G;
}

double relativeDifference(Eigen::Matrix3d a, Eigen::Matrix3d b) {
  a /= a.norm();
  b /= b.norm();
  if (a.cwiseProduct(b).sum() < 0) b = -b;
  return (a - b).norm();
}

Points2 square() { return {{0, 0}, {100, 0}, {100, 100}, {0, 100}}; }

TEST(Homography, RecoversRandomHomographiesExactlyFromFourPoints) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Matrix3d G_true = randomHomography(rng);
    Points2 a, b;
    for (int i = 0; i < 4; ++i) {
      a.emplace_back(uniform(rng, 0, 640), uniform(rng, 0, 480));
      b.push_back(applyHomography(G_true, a.back()));
    }
    const HomographyResult result = estimateHomography(a, b);
    if (result.status == HomographyStatus::kCollinearPoints) continue;  // a random draw can be degenerate
    ASSERT_TRUE(result.ok()) << toString(result.status);
    EXPECT_LT(relativeDifference(result.G, G_true), 1e-9);
    EXPECT_LT(result.rms_error, 1e-8);
  }
}

TEST(Homography, RecoversRandomHomographiesExactlyFromManyPoints) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Matrix3d G_true = randomHomography(rng);
    Points2 a, b;
    for (int i = 0; i < 12; ++i) {
      a.emplace_back(uniform(rng, 0, 640), uniform(rng, 0, 480));
      b.push_back(applyHomography(G_true, a.back()));
    }
    const HomographyResult result = estimateHomography(a, b);
    ASSERT_TRUE(result.ok()) << toString(result.status);
    EXPECT_LT(relativeDifference(result.G, G_true), 1e-9);
  }
}

TEST(Homography, GeometricRefinementReducesTransferError) {
  std::mt19937 rng(3);
  const Eigen::Matrix3d G_true = randomHomography(rng);
  Points2 a, b;
  for (int i = 0; i < 20; ++i) {
    a.emplace_back(uniform(rng, 0, 640), uniform(rng, 0, 480));
    b.push_back(applyHomography(G_true, a.back()));
  }
  b = testing::addNoise(b, 1.0, rng);
  HomographyOptions no_refinement;
  no_refinement.max_refinement_iterations = 0;
  const HomographyResult dlt = estimateHomography(a, b, no_refinement);
  const HomographyResult refined = estimateHomography(a, b);
  ASSERT_TRUE(dlt.ok());
  ASSERT_TRUE(refined.ok());
  EXPECT_LE(refined.rms_error, dlt.rms_error);
  // E|r|² = 2σ²(2n - 8)/(2n) = 1.6 px² for n = 20: rms ≈ 1.26 px.
  EXPECT_LT(refined.rms_error, 1.6);
}

TEST(Homography, RejectsFewerThanFourPoints) {
  const Points2 three = {{0, 0}, {1, 0}, {0, 1}};
  EXPECT_EQ(estimateHomography(three, three).status, HomographyStatus::kTooFewPoints);
  EXPECT_EQ(estimateHomography(Points2{}, Points2{}).status, HomographyStatus::kTooFewPoints);
}

TEST(Homography, RejectsListsOfDifferentLength) {
  Points2 five = square();
  five.emplace_back(50, 20);
  EXPECT_EQ(estimateHomography(square(), five).status, HomographyStatus::kSizeMismatch);
}

TEST(Homography, RejectsNanAndInfinity) {
  Points2 bad = square();
  bad[2].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(estimateHomography(square(), bad).status, HomographyStatus::kNonFinite);
  bad[2].x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(estimateHomography(bad, square()).status, HomographyStatus::kNonFinite);
}

TEST(Homography, RejectsHomogeneousPointsAtInfinity) {
  Points3 a = {{0, 0, 1}, {100, 0, 1}, {100, 100, 1}, {0, 100, 1}};
  Points3 b = a;
  b[1] = {1, 0, 0};
  EXPECT_EQ(estimateHomography(a, b).status, HomographyStatus::kPointAtInfinity);
}

TEST(Homography, RejectsPointsMappedAcrossTheLineAtInfinity) {
  // A self-crossing quadrilateral ("bow tie") needs the plane folded through infinity.
  const Points2 bow_tie = {{0, 0}, {100, 0}, {0, 100}, {100, 100}};
  EXPECT_EQ(estimateHomography(square(), bow_tie).status, HomographyStatus::kPointAtInfinity);
}

TEST(Homography, RejectsDuplicatePoints) {
  Points2 duplicated = {{0, 0}, {100, 0}, {100, 0}, {0, 100}, {50, 70}};
  Points2 other = {{0, 0}, {100, 0}, {90, 5}, {0, 100}, {50, 70}};
  EXPECT_EQ(estimateHomography(duplicated, other).status, HomographyStatus::kDuplicatePoints);
  EXPECT_EQ(estimateHomography(other, duplicated).status, HomographyStatus::kDuplicatePoints);
}

TEST(Homography, RejectsThreeCollinearOfFour) {
  const Points2 collinear = {{0, 0}, {50, 0}, {100, 0}, {0, 100}};
  EXPECT_EQ(estimateHomography(collinear, square()).status, HomographyStatus::kCollinearPoints);
  EXPECT_EQ(estimateHomography(square(), collinear).status, HomographyStatus::kCollinearPoints);
}

TEST(Homography, RejectsAllPointsOnOneLine) {
  Points2 line, other;
  for (int i = 0; i < 6; ++i) {
    line.emplace_back(10.0 * i, 5.0 * i + 3);
    other.emplace_back(10.0 * i + (i % 2), 7.0 * i * i);
  }
  EXPECT_EQ(estimateHomography(line, other).status, HomographyStatus::kCollinearPoints);
}

TEST(Homography, RejectsCorrespondencesThatDoNotFixTheHomography) {
  // Four of five points on one line fix only 7 of G's 8 degrees of freedom.
  const Points2 a = {{0, 0}, {10, 0}, {25, 0}, {60, 0}, {30, 40}};
  const Points2 b = {{5, 5}, {15, 6}, {31, 7}, {70, 9}, {33, 50}};
  EXPECT_EQ(estimateHomography(a, b).status, HomographyStatus::kSingular);
}

TEST(Homography, StatusesHaveReasons) {
  for (HomographyStatus status :
       {HomographyStatus::kOk, HomographyStatus::kTooFewPoints, HomographyStatus::kSizeMismatch,
        HomographyStatus::kNonFinite, HomographyStatus::kPointAtInfinity, HomographyStatus::kDuplicatePoints,
        HomographyStatus::kCollinearPoints, HomographyStatus::kSingular}) {
    EXPECT_STRNE(toString(status), "unknown");
  }
}

}  // namespace
}  // namespace daisy::geometry
