#include "geometry/homography_decomposition.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <limits>
#include <random>

#include "geometry/covariance.hpp"
#include "test_scenes.hpp"

namespace daisy::geometry {
namespace {

using testing::uniform;

/// Two cameras a, b looking at a target plane, with the truth of H_b_a = R + t nᵀ.
struct TwoViewScene {
  Eigen::Matrix3d K_a, K_b;
  Points3 points_T;
  Points2 pixels_a, pixels_b;
  Eigen::Matrix3d R;  // R_b_a
  Eigen::Vector3d t;  // x_b_a / d
  Eigen::Vector3d n;  // plane normal in a, nᵀ m̄_a = d > 0
  double d = 0;
};

/// A random scene where both cameras see every point; `min_baseline` bounds |x|/d from below and
/// `max_cos_translation_normal` bounds |cos| of the angle between the translation and the plane normal
/// (a translation along the normal makes the two physical solutions coincide: a degenerate scene).
/// `min_separation_px` is the smallest distance between two corners in either image.
TwoViewScene randomScene(std::mt19937& rng, double min_baseline = 0.1, double max_cos_translation_normal = 1.0,
                         double min_separation_px = 0) {
  for (;;) {
    TwoViewScene s;
    s.K_a = testing::randomIntrinsics(rng);
    s.K_b = testing::randomIntrinsics(rng);
    s.points_T = testing::squareCorners(uniform(rng, 0.3, 1.0));
    const Pose T_T_a = testing::randomCameraFacingPlane(rng, uniform(rng, 1.0, 4.0), 0.6);
    const Pose T_T_b = testing::randomCameraFacingPlane(rng, uniform(rng, 1.0, 4.0), 0.6);
    const Pose T_a_T = T_T_a.inverse(), T_b_T = T_T_b.inverse();
    const Pose T_b_a = T_b_T * T_T_a;
    s.pixels_a.clear();
    s.pixels_b.clear();
    for (const auto& p : s.points_T) {
      s.pixels_a.push_back(testing::projectPinhole(s.K_a, T_a_T * p));
      s.pixels_b.push_back(testing::projectPinhole(s.K_b, T_b_T * p));
    }
    s.n = T_a_T.linear().col(2);
    s.d = s.n.dot(T_a_T.translation());
    if (s.d < 0) {
      s.n = -s.n;
      s.d = -s.d;
    }
    s.R = T_b_a.linear();
    s.t = T_b_a.translation() / s.d;
    if (s.t.norm() < min_baseline) continue;
    if (std::abs(s.t.normalized().dot(s.n)) > max_cos_translation_normal) continue;
    if (!testing::insideImage(s.pixels_a) || !testing::insideImage(s.pixels_b)) continue;
    if (testing::smallestSeparation(s.pixels_a) < min_separation_px ||
        testing::smallestSeparation(s.pixels_b) < min_separation_px)
      continue;
    return s;
  }
}

HomographyDecomposition decomposeScene(const TwoViewScene& s, const Points2& pixels_b,
                                       const Eigen::Vector3d& prior) {
  const HomographyResult G = estimateHomography(s.pixels_a, pixels_b);
  if (!G.ok()) return {};
  DecompositionOptions options;
  options.normal_prior = prior;
  return decomposeHomography(euclideanHomography(G.G, s.K_a, s.K_b), normalizedPoints(s.pixels_a, s.K_a),
                             normalizedPoints(pixels_b, s.K_b), options);
}

double solutionError(const HomographySolution& solution, const TwoViewScene& s) {
  return std::max({(solution.R - s.R).norm(), (solution.t - s.t).norm() / s.t.norm(), (solution.n - s.n).norm()});
}

/// The prior a service has: the true normal off by up to 15° (a level target, a known extrinsic).
Eigen::Vector3d perturbedPrior(const Eigen::Vector3d& n, std::mt19937& rng) {
  return expSO3(uniform(rng, 0, 15 * M_PI / 180) * testing::randomUnitVector(rng)) * n;
}

TEST(HomographyDecomposition, EuclideanHomographyHasUnitMiddleSingularValue) {
  std::mt19937 rng(10);
  const TwoViewScene s = randomScene(rng);
  const HomographyResult G = estimateHomography(s.pixels_a, s.pixels_b);
  ASSERT_TRUE(G.ok());
  const Eigen::Matrix3d H = euclideanHomography(17.0 * G.G, s.K_a, s.K_b);
  EXPECT_NEAR(Eigen::JacobiSVD<Eigen::Matrix3d>(H).singularValues()(1), 1.0, 1e-12);
  const Eigen::Matrix3d H_true = s.R + s.t * s.n.transpose();
  EXPECT_LT((H - H_true).norm() / H_true.norm(), 1e-9);
}

TEST(HomographyDecomposition, TrueSolutionIsAmongCandidatesExactly) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 1000; ++trial) {
    const TwoViewScene s = randomScene(rng);
    const HomographyDecomposition result = decomposeScene(s, s.pixels_b, s.n);
    ASSERT_EQ(result.solutions.size(), 4u);
    double best = std::numeric_limits<double>::infinity();
    for (const auto& solution : result.solutions) best = std::min(best, solutionError(solution, s));
    EXPECT_LT(best, 1e-9) << "trial " << trial;
  }
}

TEST(HomographyDecomposition, DepthRatiosAreExact) {
  std::mt19937 rng(12);
  for (int trial = 0; trial < 200; ++trial) {
    const TwoViewScene s = randomScene(rng);
    const HomographyDecomposition result = decomposeScene(s, s.pixels_b, s.n);
    ASSERT_TRUE(result.ok());
    const Points2 m_a = normalizedPoints(s.pixels_a, s.K_a);
    for (size_t i = 0; i < m_a.size(); ++i) {
      // z_a = d / nᵀ m_a; z_b = z_a (R m_a + t nᵀ m_a)_z.
      const Eigen::Vector3d m = m_a[i].homogeneous();
      const double z_a = s.d / s.n.dot(m);
      const double z_b = z_a * (s.R * m + s.t * s.n.dot(m)).z();
      EXPECT_NEAR(result.depth_ratios[i], z_a / z_b, 1e-9 * z_a / z_b);
    }
  }
}

TEST(HomographyDecomposition, SelectsTheTrueSolutionInRandomScenes) {
  std::mt19937 rng(13);
  // Non-degenerate: baseline >= 0.1 d and the translation at least 30 deg off the plane normal.
  const double max_cos = std::cos(30 * M_PI / 180);
  const int trials = 5000;
  int correct = 0, correct_with_axis_prior = 0, correct_any_scene = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const TwoViewScene any = randomScene(rng);
    const HomographyDecomposition any_result = decomposeScene(any, any.pixels_b, perturbedPrior(any.n, rng));
    if (any_result.chosen >= 0 && solutionError(any_result.best(), any) < 1e-6) ++correct_any_scene;
    const TwoViewScene s = randomScene(rng, 0.1, max_cos);
    const HomographyDecomposition result = decomposeScene(s, s.pixels_b, perturbedPrior(s.n, rng));
    if (result.chosen >= 0 && solutionError(result.best(), s) < 1e-6) ++correct;
    const HomographyDecomposition axis = decomposeScene(s, s.pixels_b, Eigen::Vector3d::UnitZ());
    if (axis.chosen >= 0 && solutionError(axis.best(), s) < 1e-6) ++correct_with_axis_prior;
  }
  const double rate = static_cast<double>(correct) / trials;
  std::printf("decomposition selection in non-degenerate scenes: %d/%d = %.2f%% correct with a normal prior "
              "within 15 deg, %.2f%% with the optical axis as prior (tilt up to 34 deg); "
              "in all scenes (translation along the normal included) %.2f%%\n",
              correct, trials, 100 * rate, 100.0 * correct_with_axis_prior / trials,
              100.0 * correct_any_scene / trials);
  EXPECT_GE(rate, 0.99);
}

TEST(HomographyDecomposition, ReportsTheMarginToTheRunnerUp) {
  std::mt19937 rng(14);
  const TwoViewScene s = randomScene(rng, 0.3);
  const HomographyDecomposition result = decomposeScene(s, s.pixels_b, s.n);
  ASSERT_TRUE(result.ok());
  EXPECT_GT(result.margin_rad, 0);
  int positive = 0;
  double runner_up = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < result.solutions.size(); ++k) {
    if (!result.solutions[k].positive_depth) continue;
    ++positive;
    if (static_cast<int>(k) != result.chosen) runner_up = std::min(runner_up, result.solutions[k].normal_error_rad);
  }
  EXPECT_EQ(positive, 2);
  EXPECT_NEAR(result.margin_rad, runner_up - result.best().normal_error_rad, 1e-12);
  DecompositionOptions strict;
  strict.normal_prior = s.n;
  strict.min_margin_rad = result.margin_rad + 0.01;
  const HomographyResult G = estimateHomography(s.pixels_a, s.pixels_b);
  const auto ambiguous = decomposeHomography(euclideanHomography(G.G, s.K_a, s.K_b), normalizedPoints(s.pixels_a, s.K_a),
                                             normalizedPoints(s.pixels_b, s.K_b), strict);
  EXPECT_EQ(ambiguous.status, DecompositionStatus::kAmbiguous);
}

TEST(HomographyDecomposition, PureRotationIsReported) {
  const Eigen::Matrix3d R = expSO3(Eigen::Vector3d(0.1, -0.2, 0.3));
  const Points2 m_a = {{0, 0}, {0.1, 0}, {0.1, 0.1}, {0, 0.1}};
  Points2 m_b;
  for (const auto& m : m_a) m_b.push_back((R * m.homogeneous()).hnormalized());
  const HomographyDecomposition result = decomposeHomography(2.5 * R, m_a, m_b);
  EXPECT_EQ(result.status, DecompositionStatus::kPureRotation);
  ASSERT_EQ(result.solutions.size(), 1u);
  EXPECT_LT((result.solutions[0].R - R).norm(), 1e-9);
}

TEST(HomographyDecomposition, RejectsInvalidHomographies) {
  const Points2 m = {{0, 0}, {0.1, 0}, {0.1, 0.1}, {0, 0.1}};
  Eigen::Matrix3d nan = Eigen::Matrix3d::Identity();
  nan(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(decomposeHomography(nan, m, m).status, DecompositionStatus::kInvalidHomography);
  Eigen::Matrix3d singular = Eigen::Matrix3d::Identity();
  singular(2, 2) = 0;
  EXPECT_EQ(decomposeHomography(singular, m, m).status, DecompositionStatus::kInvalidHomography);
  EXPECT_EQ(decomposeHomography(Eigen::Matrix3d::Identity(), {}, {}).status, DecompositionStatus::kInvalidHomography);
}

TEST(HomographyDecomposition, RejectsPointsBehindEveryCandidate) {
  // Reference points on both sides of the plane's horizon: no normal has them all in front.
  std::mt19937 rng(15);
  const TwoViewScene s = randomScene(rng);
  const HomographyResult G = estimateHomography(s.pixels_a, s.pixels_b);
  Points2 m_a = normalizedPoints(s.pixels_a, s.K_a), m_b = normalizedPoints(s.pixels_b, s.K_b);
  for (auto& m : m_a) m = -m * 50.0;
  const auto result = decomposeHomography(euclideanHomography(G.G, s.K_a, s.K_b), m_a, m_b);
  EXPECT_NE(result.status, DecompositionStatus::kOk);
}

TEST(HomographyDecomposition, NoiseIsConsistentWithPropagatedCovariance) {
  // NEES of (log(R_trueᵀ R), t, n_x/n_z, n_y/n_z) against the covariance propagated from σ = 0.5 px,
  // in non-degenerate scenes whose targets span at least 200 px (where first order holds: four points
  // fix all eight parameters, and a small target makes R, t and n strongly non-linear in the pixels).
  std::mt19937 rng(16);
  const double sigma = 0.5;
  const int trials = 400, dim = 8;
  double nees_sum = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const TwoViewScene s = randomScene(rng, 0.3, std::cos(30 * M_PI / 180), 200);
    const auto estimateVector = [&](const Eigen::VectorXd& pixels_b_flat) {
      Points2 pixels_b(4);
      for (int i = 0; i < 4; ++i) pixels_b[static_cast<size_t>(i)] = pixels_b_flat.segment<2>(2 * i);
      const HomographyDecomposition result = decomposeScene(s, pixels_b, s.n);
      Eigen::VectorXd y = Eigen::VectorXd::Constant(dim, std::numeric_limits<double>::quiet_NaN());
      if (result.chosen < 0) return y;
      const HomographySolution& b = result.best();
      y << logSO3(s.R.transpose() * b.R), b.t, b.n.x() / b.n.z(), b.n.y() / b.n.z();
      return y;
    };
    Eigen::VectorXd truth_flat(8), noisy_flat(8);
    const Points2 noisy = testing::addNoise(s.pixels_b, sigma, rng);
    for (int i = 0; i < 4; ++i) {
      truth_flat.segment<2>(2 * i) = s.pixels_b[static_cast<size_t>(i)];
      noisy_flat.segment<2>(2 * i) = noisy[static_cast<size_t>(i)];
    }
    const Eigen::VectorXd y_true = estimateVector(truth_flat);
    const Eigen::VectorXd y = estimateVector(noisy_flat);
    ASSERT_TRUE(y.allFinite());
    const Eigen::MatrixXd P =
        propagateCovariance(estimateVector, noisy_flat, sigma * sigma * Eigen::MatrixXd::Identity(8, 8));
    const Eigen::VectorXd e = y - y_true;
    nees_sum += e.dot(P.ldlt().solve(e));
  }
  const double nees = nees_sum / trials;
  const auto [lo, hi] = testing::neesBounds95(trials, dim);
  std::printf("decomposition NEES %.3f (95%% bounds %.3f..%.3f, dim %d)\n", nees, lo, hi, dim);
  EXPECT_GT(nees, lo);
  EXPECT_LT(nees, hi);
}

}  // namespace
}  // namespace daisy::geometry
