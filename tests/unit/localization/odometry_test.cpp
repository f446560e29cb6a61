// localization/odometry.hpp: dead reckoning on wheel odometry is exact for exact odometry, its covariance
// is what noisy odometry does (Monte Carlo NEES), and it refuses what it cannot span. With odometry a
// track (localization/pose_track.hpp) coasts through a stretch without fixes and still gates a wrong fix
// after it.
#include "localization/odometry.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "geometry/rotation.hpp"
#include "localization/gated_mean.hpp"
#include "localization/pose_track.hpp"
#include "planar_poses.hpp"

namespace daisy::localization {
namespace {

using testing::planarCovarianceOf;
using testing::planarPoseAt;

constexpr std::int64_t kStepNs = 33'333'333;  // 30 Hz

/// A robot driving 0.5 m/s on a circle of radius 2 m (0.25 rad/s), at t seconds.
Pose arcAt(double t) {
  const double a = 0.25 * t;
  return planarPoseAt(2 * std::sin(a), 2 - 2 * std::cos(a), a);
}

struct Noise {
  double sigma_v = 0.03, sigma_w = 0.02;
  Matrix6 covariance() const { return planarCovarianceOf(sigma_v, sigma_w); }
};

/// Odometry of `path` from 0 to `seconds`: each step's true motion with the error the history assumes
/// (right, in V: ε = n Δt, n ~ N(0, Σ)); no noise without `rng`.
std::vector<OdometrySample> odometry(double seconds, const Noise& noise, std::mt19937* rng) {
  std::normal_distribution<double> n(0, 1);
  std::vector<OdometrySample> out;
  Pose T_O_V = Pose::Identity();
  for (std::int64_t stamp = 0; stamp * 1e-9 <= seconds; stamp += kStepNs) {
    if (!out.empty()) {
      const double dt = kStepNs * 1e-9;
      const Pose D = arcAt((stamp - kStepNs) * 1e-9).inverse() * arcAt(stamp * 1e-9);
      Pose error = Pose::Identity();
      if (rng) {
        error.translation() = Eigen::Vector3d(noise.sigma_v * n(*rng) * dt, noise.sigma_v * n(*rng) * dt, 0);
        error.linear() = geometry::yawRotation(noise.sigma_w * n(*rng) * dt);
      }
      T_O_V = T_O_V * D * error;
    }
    out.push_back({stamp, T_O_V, noise.covariance()});
  }
  return out;
}

OdometryHistory historyOf(const std::vector<OdometrySample>& samples) {
  OdometryHistory h;
  for (const auto& s : samples) EXPECT_TRUE(h.add(s));
  return h;
}

double planarNees(const Pose& estimate, const Matrix6& covariance, const Pose& truth) {
  Eigen::Vector3d e(estimate.translation().x() - truth.translation().x(),
                    estimate.translation().y() - truth.translation().y(),
                    geometry::yawOf(estimate.linear() * truth.linear().transpose()));
  Eigen::Matrix3d C;
  const int axes[3] = {0, 1, 5};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) C(i, j) = covariance(axes[i], axes[j]);
  return e.dot(C.ldlt().solve(e));
}

TEST(Odometry, ExactOdometryCarriesAPoseExactlyBetweenAndBeyondSamples) {
  const OdometryHistory h = historyOf(odometry(10, Noise{}, nullptr));
  // From a stamp between samples to one 100 ms past the newest (extrapolated on the last twist).
  const std::int64_t from = 1'234'567'890, to = 10'000'000'000 + 100'000'000;
  const auto carried = h.carry(arcAt(from * 1e-9), Matrix6::Zero(), from, to);
  ASSERT_TRUE(carried);
  const Pose truth = arcAt(to * 1e-9);
  EXPECT_LT((carried->T_G_V.translation() - truth.translation()).norm(), 1e-4);
  EXPECT_LT(geometry::rotationAngle(carried->T_G_V.linear() * truth.linear().transpose()), 1e-4);
  // Its velocity: 0.5 m/s along the heading, 0.25 rad/s.
  EXPECT_NEAR(carried->velocity_G.head<3>().norm(), 0.5, 1e-3);
  EXPECT_NEAR(carried->velocity_G(5), 0.25, 1e-3);
}

TEST(Odometry, CovarianceOfNoisyOdometryMatchesItsErrors) {
  // 400 runs of 8 s of noisy odometry from a known start (σ 2 mm, 0.1°): the NEES of the carried pose
  // over x, y, yaw averages 3 (χ²₃); its 95% band for the mean of 400 is 3 ± 1.96·√(6/400) = [2.76, 3.24].
  // Most of the lateral error comes from the heading's random walk (σ_ω 0.05 rad/s): without the lever
  // arm of composeJacobian the mean NEES is 13.7.
  std::mt19937 rng(7);
  Noise noise;
  noise.sigma_w = 0.05;
  const Matrix6 P0 = planarCovarianceOf(0.002, 0.1 * M_PI / 180);
  std::normal_distribution<double> n(0, 1);
  const int runs = 400;
  double nees = 0, spread = 0;
  for (int run = 0; run < runs; ++run) {
    const Pose start = planarPoseAt(0.002 * n(rng), 0.002 * n(rng), 0.1 * M_PI / 180 * n(rng));
    const OdometryHistory h = historyOf(odometry(8, noise, &rng));
    const std::int64_t to = 240 * kStepNs;
    const auto carried = h.carry(start, P0, 0, to);
    ASSERT_TRUE(carried);
    // The truth starts at arcAt(0) = identity, of which `start` is an estimate with covariance P0.
    const Pose truth = arcAt(to * 1e-9);
    nees += planarNees(carried->T_G_V, carried->covariance, truth);
    spread += std::sqrt(carried->covariance(1, 1));
  }
  nees /= runs;
  std::printf("odometry: %d runs of 8 s (4 m on an arc), mean NEES %.2f (χ²₃ band for the mean [2.76, 3.24]), "
              "mean lateral σ %.1f mm\n", runs, nees, spread / runs * 1e3);
  EXPECT_GT(nees, 2.76);
  EXPECT_LT(nees, 3.24);
}

TEST(Odometry, RefusesWhatItCannotSpan) {
  auto samples = odometry(3, Noise{}, nullptr);
  OdometryHistory h = historyOf(samples);
  EXPECT_FALSE(h.add(samples.back())) << "a sample not newer than the newest";
  const Pose T = Pose::Identity();
  EXPECT_FALSE(h.carry(T, Matrix6::Zero(), 0, 3'500'000'000)) << "0.5 s past the newest";
  EXPECT_FALSE(h.carry(T, Matrix6::Zero(), 1'000'000'000, 1'000'000'000)) << "an empty interval";
  EXPECT_TRUE(h.carry(T, Matrix6::Zero(), 0, 3'100'000'000));
  // The odometry stopped for 2 s: nothing across the gap.
  EXPECT_TRUE(h.add({5'100'000'000, samples.back().T_O_V, Noise{}.covariance()}));
  EXPECT_FALSE(h.carry(T, Matrix6::Zero(), 2'000'000'000, 5'000'000'000));
  EXPECT_FALSE(OdometryHistory().carry(T, Matrix6::Zero(), 0, 1));
}

/// Fixes of the arc (σ 2 mm, 0.2°) at 30 Hz, except in [gap_from, gap_to) s.
struct ArcRun {
  int coasted = 0, outliers = 0;
  double longest_unfixed_s = 0, worst_coast_sigmas = 0, worst_coast_m = 0;
  TrackCheck after_gap;
};

ArcRun driveArc(bool with_odometry, double gap_from, double gap_to, const Pose* wrong_after_gap) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 1);
  const Matrix6 fix_covariance = planarCovarianceOf(0.002, 0.2 * M_PI / 180);
  const auto samples = odometry(12, Noise{}, &rng);
  PoseTrack track;
  ArcRun run;
  bool gap_done = false;
  for (const auto& sample : samples) {
    if (with_odometry) track.addOdometry(sample);
    if (sample.stamp_ns == 0) continue;
    const double t = sample.stamp_ns * 1e-9;
    const Pose truth = arcAt(t);
    if (t >= gap_from && t < gap_to) {
      if (const auto coasted = track.coast(sample.stamp_ns)) {
        ++run.coasted;
        run.longest_unfixed_s = std::max(run.longest_unfixed_s, coasted->since_fix_ns * 1e-9);
        const double e = (coasted->T_G_V.translation() - truth.translation()).norm();
        run.worst_coast_m = std::max(run.worst_coast_m, e);
        run.worst_coast_sigmas =
            std::max(run.worst_coast_sigmas, e / std::sqrt(coasted->covariance.topLeftCorner<3, 3>().trace()));
      }
      continue;
    }
    Pose fix = planarPoseAt(truth.translation().x() + 0.002 * n(rng), truth.translation().y() + 0.002 * n(rng),
                            geometry::yawOf(truth.linear()) + 0.2 * M_PI / 180 * n(rng));
    if (t >= gap_to && !gap_done && wrong_after_gap) fix = *wrong_after_gap * fix;
    const TrackCheck check = track.update(sample.stamp_ns, fix, fix_covariance);
    if (t >= gap_to && !gap_done) {
      run.after_gap = check;
      gap_done = true;
    }
    run.outliers += check.decision == TrackDecision::kOutlier;
  }
  return run;
}

TEST(Odometry, ATrackCoastsThroughFiveSecondsWithoutFixesOnOdometry) {
  const ArcRun with = driveArc(true, 4, 9, nullptr);
  const ArcRun without = driveArc(false, 4, 9, nullptr);
  std::printf("5 s without fixes on an arc: with odometry %d coasted poses (%.2f s), worst %.1f mm (%.2f σ), "
              "back on the track (d² %.2f, correction %.1f mm); without, %d coasted (%.2f s), then %s\n",
              with.coasted, with.longest_unfixed_s, with.worst_coast_m * 1e3, with.worst_coast_sigmas,
              with.after_gap.mahalanobis2, with.after_gap.correction_m * 1e3, without.coasted,
              without.longest_unfixed_s, toString(without.after_gap.decision));
  EXPECT_GE(with.coasted, 149);  // every frame of the gap
  EXPECT_LE(with.worst_coast_sigmas, 3.0);
  EXPECT_LT(with.worst_coast_m, 0.10);
  EXPECT_EQ(with.after_gap.decision, TrackDecision::kConsistent);
  EXPECT_EQ(with.outliers, 0);
  // Without odometry the coast ends after max_coast_ns and the track starts again after the gap.
  EXPECT_LE(without.longest_unfixed_s, 1.0 + 1e-9);
  EXPECT_EQ(without.after_gap.decision, TrackDecision::kStarted);
}

TEST(Odometry, AWrongFixAfterAStretchWithoutFixesIsGatedOnOdometry) {
  // The first fix after 5 s is 30 cm off (a flipped or misread target): with odometry it is an outlier;
  // without, the track has lapsed and takes it as a new start.
  Pose shift = Pose::Identity();
  shift.translation() = Eigen::Vector3d(0.3, 0, 0);
  const ArcRun with = driveArc(true, 4, 9, &shift);
  const ArcRun without = driveArc(false, 4, 9, &shift);
  EXPECT_EQ(with.after_gap.decision, TrackDecision::kOutlier) << "d² " << with.after_gap.mahalanobis2;
  EXPECT_EQ(without.after_gap.decision, TrackDecision::kStarted);
}

}  // namespace
}  // namespace daisy::localization
