#include "mapping/pose_graph.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "geometry/target_corners.hpp"
#include "map_test_support.hpp"

namespace daisy::mapping {
namespace {

using testing::faceDown;

constexpr int kTargets = 10;
constexpr double kSpacing = 0.8;
constexpr double kSigmaPx = 0.5;

/// The synthetic corners' noise is white: their sightings are independent.
GraphOptions independentSightings() {
  GraphOptions options;
  options.correlated_sightings = false;
  return options;
}

/// An aisle of overhead tags 2.5 m up and a vehicle with one upward camera driving under it and back,
/// its corners projected exactly and disturbed by white noise of kSigmaPx.
struct Aisle {
  std::vector<Pose> truth;
  std::vector<Pose> keyframe_truth;
  PoseGraph graph;
  std::mt19937 rng{7};

  explicit Aisle(GraphOptions options = independentSightings()) : graph(options) {
    for (int j = 0; j < kTargets; ++j) {
      Pose T = faceDown({kSpacing * j, 0.1 * std::sin(j), 2.5});
      T.linear() = Eigen::AngleAxisd(0.7 * j, Eigen::Vector3d::UnitZ()).toRotationMatrix() * T.linear();
      truth.push_back(T);
    }
    GraphCamera camera;
    camera.K << 500, 0, 320, 0, 500, 240, 0, 0, 1;
    const auto corners = geometry::targetCorners(0.3, 0.3);
    std::normal_distribution<double> pixel(0, kSigmaPx), start(0, 0.02);
    for (int pass = 0; pass < 2; ++pass) {
      for (double x = 0; x <= kSpacing * (kTargets - 1) + 1e-9; x += 0.2) {
        Pose T_G_V = Pose::Identity();
        T_G_V.translation() = Eigen::Vector3d(pass ? kSpacing * (kTargets - 1) - x : x, pass ? 0.05 : -0.05, 0);
        T_G_V.linear() = Eigen::AngleAxisd(pass ? M_PI : 0.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        Keyframe keyframe;
        keyframe.T_G_V = T_G_V;
        keyframe.T_G_V.translation() += Eigen::Vector3d(start(rng), start(rng), 0);
        for (int j = 0; j < kTargets; ++j) {
          GraphSighting s;
          s.target_id = static_cast<std::uint64_t>(j);
          s.camera = camera;
          s.corners_T = corners;
          bool inside = true;
          for (int i = 0; i < 4; ++i) {
            const Eigen::Vector3d p_C = (T_G_V * camera.T_V_C).inverse() * (truth[j] * corners[i]);
            const Eigen::Vector2d u = (camera.K * p_C).hnormalized();
            inside = inside && p_C.z() > 0 && u.x() > 0 && u.x() < 640 && u.y() > 0 && u.y() < 480;
            s.pixels_px[i] = u + Eigen::Vector2d(pixel(rng), pixel(rng));
            s.covariances_px2[i] = kSigmaPx * kSigmaPx * Eigen::Matrix2d::Identity();
          }
          if (inside) keyframe.sightings.push_back(s);
        }
        keyframe_truth.push_back(T_G_V);
        graph.addKeyframe(keyframe);
      }
    }
  }

  /// The targets started off by a drift that grows along the aisle (1 cm and 3 mrad per target); the
  /// first fixed at its truth.
  std::map<std::uint64_t, GraphTarget> drifted() const {
    std::map<std::uint64_t, GraphTarget> targets;
    for (int j = 0; j < kTargets; ++j) {
      Vector6 drift;
      drift << 0, 0.01 * j, 0.005 * j, 0, 0, 0.003 * j;
      targets[static_cast<std::uint64_t>(j)] = {j == 0 ? truth[0] : applyPerturbation(drift, truth[j]), j == 0, {}};
    }
    return targets;
  }
};

double positionError(const Pose& a, const Pose& b) { return (a.translation() - b.translation()).norm(); }

TEST(PoseGraph, PullsADriftedChainBackToItsCorners) {
  Aisle aisle;
  const GraphResult result = aisle.graph.optimise(aisle.drifted());
  ASSERT_TRUE(result.ok) << result.message;
  ASSERT_EQ(result.targets.size(), static_cast<std::size_t>(kTargets - 1));
  EXPECT_FALSE(result.targets.count(0)) << "the fixed target is not an output";
  double worst = 0, nees = 0;
  for (const auto& [id, target] : result.targets) {
    const Pose& truth = aisle.truth[id];
    worst = std::max(worst, positionError(target.T_G_T, truth));
    EXPECT_LT(positionError(target.T_G_T, truth), 3 * std::sqrt(target.covariance.topLeftCorner<3, 3>().trace()))
        << "target " << id << " is off by more than 3σ of its own covariance";
    const Vector6 e = poseDifference(target.T_G_T, truth);
    nees += e.dot(target.covariance.ldlt().solve(e));
    EXPECT_GT(target.sightings, 5);
  }
  nees /= static_cast<double>(result.targets.size());
  std::printf("worst target %.2f mm (started 9 cm off), mean NEES %.2f, χ²/residual %.2f, %zu keyframes, %.1f ms\n",
              worst * 1e3, nees, result.chi2_per_residual, result.keyframes, result.seconds * 1e3);
  EXPECT_LT(worst, 0.012);
  // Six axes; the targets' errors are correlated along the chain, so their mean NEES spreads widely.
  EXPECT_GT(nees, 1.0);
  EXPECT_LT(nees, 12.0);
  EXPECT_NEAR(result.chi2_per_residual, 1.0, 0.2);
  double keyframe_worst = 0;
  for (std::size_t k = 0; k < aisle.keyframe_truth.size(); ++k)
    keyframe_worst = std::max(keyframe_worst, positionError(aisle.graph.keyframes()[k].T_G_V, aisle.keyframe_truth[k]));
  EXPECT_LT(keyframe_worst, 0.01) << "the keyframes keep their optimised poses";
}

TEST(PoseGraph, AnAirVehicleIsSolvedInSixDegreesOfFreedom) {
  GraphOptions six_dof = independentSightings();
  six_dof.planar = false;
  Aisle aisle(six_dof);
  const GraphResult result = aisle.graph.optimise(aisle.drifted());
  ASSERT_TRUE(result.ok) << result.message;
  for (const auto& [id, target] : result.targets) EXPECT_LT(positionError(target.T_G_T, aisle.truth[id]), 0.015) << id;
}

TEST(PoseGraph, OneWrongDetectionDoesNotBendTheChain) {
  Aisle aisle;
  // Target 5's corners in one keyframe shifted by 18 px (unweighted, targets 8 and 9 moved 15 and 22 mm): a wrong quad with the right id.
  PoseGraph bad(independentSightings());
  bool corrupted = false;
  for (Keyframe k : aisle.graph.keyframes()) {
    for (auto& s : k.sightings) {
      if (s.target_id != 5 || corrupted) continue;
      for (auto& p : s.pixels_px) p += Eigen::Vector2d(15, -10);
      corrupted = true;
    }
    bad.addKeyframe(k);
  }
  ASSERT_TRUE(corrupted);
  const GraphResult clean = aisle.graph.optimise(aisle.drifted());
  const GraphResult result = bad.optimise(aisle.drifted());
  ASSERT_TRUE(result.ok && clean.ok) << result.message;
  for (const auto& [id, target] : result.targets)
    EXPECT_LT(positionError(target.T_G_T, clean.targets.at(id).T_G_T), 0.002) << id;
}

TEST(PoseGraph, APriorAloneAnchorsTheGraph) {
  Aisle aisle;
  auto targets = aisle.drifted();
  targets[0].fixed = false;
  EXPECT_FALSE(aisle.graph.optimise(targets).ok) << "no anchor";
  targets[0].prior = GraphTarget::Prior{aisle.truth[0], testing::diagonalCovariance(0.001, 0.001)};
  const GraphResult result = aisle.graph.optimise(targets);
  ASSERT_TRUE(result.ok) << result.message;
  ASSERT_TRUE(result.targets.count(0));
  EXPECT_LT(positionError(result.targets.at(0).T_G_T, aisle.truth[0]), 0.003);
  EXPECT_LT(result.targets.at(0).covariance(0, 0), 0.001 * 0.001 * 1.01) << "no looser than its prior";
  for (const auto& [id, target] : result.targets) EXPECT_LT(positionError(target.T_G_T, aisle.truth[id]), 0.015) << id;
}

}  // namespace
}  // namespace daisy::mapping
