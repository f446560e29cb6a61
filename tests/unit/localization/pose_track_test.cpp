// localization/pose_track.hpp: a vehicle's track takes the fixes of real motion (stops, reversals, U-turns,
// noise, missing fixes) and refuses gross wrong ones, restarting when the vehicle really is elsewhere.
#include "localization/pose_track.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "geometry/rotation.hpp"
#include "planar_poses.hpp"
#include "localization/gated_mean.hpp"

namespace daisy::localization {
namespace {

constexpr std::int64_t kFrameNs = 33'333'333;  // 30 Hz

using testing::planarCovarianceOf;
using testing::planarPoseAt;

struct Waypoint {
  double t, x, y, yaw;
};

/// A greenhouse robot's day in piecewise-linear motion (velocity steps at every waypoint, as the
/// simulator drives): stand, 0.5 m/s down the aisle, stop, reverse at 0.5 m/s, then a U-turn of radius
/// 0.5 m at 0.5 m/s (1 rad/s), and back.
std::vector<Waypoint> aisleDay() {
  std::vector<Waypoint> w = {{0, 0, 0, 0}, {1, 0, 0, 0}, {9, 4, 0, 0}, {10, 4, 0, 0}, {14, 2, 0, 0}, {16, 3, 0, 0}};
  const double r = 0.5, omega = 1.0;
  const int steps = 12;
  for (int i = 1; i <= steps; ++i) {
    const double a = M_PI * i / steps;
    w.push_back({16 + a / omega, 3 + r * std::sin(a), r - r * std::cos(a), a});
  }
  w.push_back({w.back().t + 6, 0, 2 * r, M_PI});
  return w;
}

Pose poseAt(const std::vector<Waypoint>& w, double t) {
  std::size_t i = 0;
  while (i + 2 < w.size() && w[i + 1].t <= t) ++i;
  const double a = std::clamp((t - w[i].t) / (w[i + 1].t - w[i].t), 0.0, 1.0);
  return planarPoseAt((1 - a) * w[i].x + a * w[i + 1].x, (1 - a) * w[i].y + a * w[i + 1].y,
                    (1 - a) * w[i].yaw + a * w[i + 1].yaw);
}

/// A fix: the true pose with noise of σ 2 mm and 0.2°, as its covariance says.
Pose noisy(const Pose& T, std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  return planarPoseAt(T.translation().x() + 0.002 * n(rng), T.translation().y() + 0.002 * n(rng),
                    geometry::yawOf(T.linear()) + 0.2 * M_PI / 180 * n(rng));
}

const Matrix6 kFixCovariance = planarCovarianceOf(0.002, 0.2 * M_PI / 180);

TEST(PoseTrack, TakesEveryFixOfStopsReversalsAndUTurnsWithMissingFixes) {
  const auto day = aisleDay();
  std::mt19937 rng(1);
  std::bernoulli_distribution missing(0.2);
  PoseTrack track;
  int fixes = 0, started = 0;
  double worst_d2 = 0;
  for (std::int64_t stamp = kFrameNs; stamp * 1e-9 < day.back().t; stamp += kFrameNs) {
    if (missing(rng)) continue;
    const TrackCheck c = track.update(stamp, noisy(poseAt(day, stamp * 1e-9), rng), kFixCovariance);
    ++fixes;
    started += c.decision == TrackDecision::kStarted;
    ASSERT_TRUE(c.decision == TrackDecision::kStarted || c.decision == TrackDecision::kConsistent)
        << "t = " << stamp * 1e-9 << " s: " << toString(c.decision) << ", d² " << c.mahalanobis2;
    worst_d2 = std::max(worst_d2, c.mahalanobis2);
  }
  EXPECT_EQ(started, 1);
  EXPECT_GT(fixes, 500);
  std::printf("pose_track: %d fixes of stops, a reversal and a U-turn, none gated; worst d² %.2f (gate %.2f)\n", fixes,
              worst_d2, kChi2Gate3Dof);
}

/// The track after `seconds` of the aisle day, ready for the next fix at `next_stamp`.
PoseTrack trackAfter(double seconds, std::int64_t* next_stamp) {
  const auto day = aisleDay();
  std::mt19937 rng(2);
  PoseTrack track;
  std::int64_t stamp = kFrameNs;
  for (; stamp * 1e-9 < seconds; stamp += kFrameNs) track.update(stamp, noisy(poseAt(day, stamp * 1e-9), rng), kFixCovariance);
  *next_stamp = stamp;
  return track;
}

TEST(PoseTrack, ItsFilteredPoseIsSurerThanOneFixAndItsDistanceIsTheGates) {
  std::int64_t stamp = 0;
  PoseTrack track = trackAfter(5.0, &stamp);
  const auto filtered = track.filtered();
  ASSERT_TRUE(filtered.has_value());
  // Weighed over the fixes, x, y and yaw are surer than one fix says; the axes the track does not
  // estimate keep the fix's covariance.
  for (int axis : {0, 1, 5}) EXPECT_LT(filtered->covariance(axis, axis), kFixCovariance(axis, axis)) << axis;
  EXPECT_EQ(filtered->covariance(2, 2), kFixCovariance(2, 2));
  std::mt19937 rng(9);
  const Pose fix = noisy(poseAt(aisleDay(), stamp * 1e-9), rng);
  const auto d2 = track.distance2(stamp, fix, kFixCovariance);
  ASSERT_TRUE(d2.has_value());
  EXPECT_FALSE(track.distance2(stamp - kFrameNs, fix, kFixCovariance).has_value());  // not newer
  EXPECT_DOUBLE_EQ(track.update(stamp, fix, kFixCovariance).mahalanobis2, *d2);
  EXPECT_FALSE(PoseTrack().distance2(stamp, fix, kFixCovariance).has_value());  // no track
}

TEST(PoseTrack, RefusesAGrossWrongFixAndTakesTheNextRightOne) {
  const auto day = aisleDay();
  struct Wrong {
    const char* what;
    double dx, dyaw;
  };
  for (const Wrong wrong : {Wrong{"2.4 m away", 2.4, 0}, Wrong{"10 cm away", 0.10, 0}, Wrong{"flipped", 0, M_PI},
                            Wrong{"turned 10°", 0, 10 * M_PI / 180}}) {
    std::int64_t stamp = 0;
    PoseTrack track = trackAfter(5.0, &stamp);  // moving at 0.5 m/s
    const Pose truth = poseAt(day, stamp * 1e-9);
    const Pose bad = planarPoseAt(truth.translation().x() + wrong.dx, truth.translation().y(),
                                geometry::yawOf(truth.linear()) + wrong.dyaw);
    const TrackCheck c = track.update(stamp, bad, kFixCovariance);
    EXPECT_EQ(c.decision, TrackDecision::kOutlier) << wrong.what << ": d² " << c.mahalanobis2;
    stamp += kFrameNs;
    EXPECT_EQ(track.update(stamp, poseAt(day, stamp * 1e-9), kFixCovariance).decision, TrackDecision::kConsistent)
        << wrong.what;
  }
}

TEST(PoseTrack, GatesAFixSomeCentimetresOrDegreesOffAt30Hz) {
  const auto day = aisleDay();
  // The smallest offset along x, and of yaw, that the track refuses while the robot drives at 0.5 m/s.
  const auto smallestGated = [&](bool yaw) {
    for (double offset = 0.001; offset < 1.0; offset *= 1.05) {
      std::int64_t stamp = 0;
      PoseTrack track = trackAfter(5.0, &stamp);
      const Pose truth = poseAt(day, stamp * 1e-9);
      const Pose off = planarPoseAt(truth.translation().x() + (yaw ? 0 : offset), truth.translation().y(),
                                  geometry::yawOf(truth.linear()) + (yaw ? offset : 0));
      if (track.update(stamp, off, kFixCovariance).decision == TrackDecision::kOutlier) return offset;
    }
    return 1.0;
  };
  const double position_m = smallestGated(false), yaw_rad = smallestGated(true);
  std::printf("pose_track: at 30 Hz a fix %.1f cm or %.1f deg off the prediction is an outlier\n", position_m * 100,
              yaw_rad * 180 / M_PI);
  EXPECT_LT(position_m, 0.06);
  EXPECT_GT(position_m, 0.01);  // the velocity steps of real driving stay inside
  EXPECT_LT(yaw_rad, 6 * M_PI / 180);
}

TEST(PoseTrack, RestartsWhereAgreeingFixesSayTheVehicleIsAfterItWasCarriedAway) {
  std::int64_t stamp = 0;
  PoseTrack track = trackAfter(3.0, &stamp);
  // Carried 3 m to the side while standing still: the fixes agree with one another, not with the track.
  const Pose there = planarPoseAt(1.0, 3.0, 0.5);
  const int after = track.options().reinitialise_after;
  for (int k = 1; k <= after + 3; ++k, stamp += kFrameNs) {
    const TrackDecision d = track.update(stamp, there, kFixCovariance).decision;
    const TrackDecision expected = k < after    ? TrackDecision::kOutlier
                                   : k == after ? TrackDecision::kReinitialised
                                                : TrackDecision::kConsistent;
    EXPECT_EQ(d, expected) << k;
  }
  ASSERT_TRUE(track.pose());
  EXPECT_LT((track.pose()->translation() - there.translation()).norm(), 1e-3);
}

TEST(PoseTrack, WrongFixesThatDisagreeAmongThemselvesNeverTakeOver) {
  std::int64_t stamp = 0;
  PoseTrack track = trackAfter(3.0, &stamp);
  // Misreads scattered 5-8 m around the robot for 0.67 s (the track's own uncertainty grows while it
  // takes nothing: after a second a fix a few metres off is no longer implausible).
  const Pose at = *track.pose();
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> distance(5, 8), angle(-M_PI, M_PI);
  for (int k = 0; k < 20; ++k, stamp += kFrameNs) {
    const double d = distance(rng), a = angle(rng);
    const Pose wrong = planarPoseAt(at.translation().x() + d * std::cos(a), at.translation().y() + d * std::sin(a), angle(rng));
    EXPECT_EQ(track.update(stamp, wrong, kFixCovariance).decision, TrackDecision::kOutlier) << k;
  }
}

TEST(PoseTrack, AGapOrAStampGoingBackStartsAgain) {
  std::int64_t stamp = 0;
  PoseTrack track = trackAfter(3.0, &stamp);
  const Pose far = planarPoseAt(10, 10, 1);
  EXPECT_EQ(track.update(stamp + 3'000'000'000, far, kFixCovariance).decision, TrackDecision::kStarted);
  EXPECT_EQ(track.update(1000, planarPoseAt(0, 0, 0), kFixCovariance).decision, TrackDecision::kStarted);
}

TEST(PoseTrack, CoastsWithoutFixesWithGrowingCovarianceAndSaysHowFarOffItWas) {
  const auto day = aisleDay();
  std::int64_t stamp = 0;
  PoseTrack track = trackAfter(3.0, &stamp);  // 0.5 m/s down the aisle until t = 9 s
  const std::int64_t last_fix = stamp - kFrameNs;
  EXPECT_FALSE(track.coast(last_fix).has_value()) << "no coast at the last fix";
  double previous_sigma = 0;
  for (const double after_s : {0.1, 0.5, 1.0}) {
    const std::int64_t at = last_fix + static_cast<std::int64_t>(after_s * 1e9);
    const auto coasted = track.coast(at);
    ASSERT_TRUE(coasted.has_value()) << after_s;
    EXPECT_EQ(coasted->since_fix_ns, at - last_fix);
    const Pose truth = poseAt(day, at * 1e-9);
    const double error = (coasted->T_G_V.translation() - truth.translation()).norm();
    const double sigma = std::sqrt(coasted->covariance(0, 0) + coasted->covariance(1, 1));
    EXPECT_LT(error, 0.02) << "constant velocity coasts well, " << after_s << " s";
    EXPECT_LT(error, 3 * sigma) << after_s;
    EXPECT_GT(sigma, previous_sigma) << "the covariance grows, " << after_s << " s";
    previous_sigma = sigma;
    // The axes the track does not estimate keep the last fix's covariance.
    EXPECT_DOUBLE_EQ(coasted->covariance(2, 2), kFixCovariance(2, 2));
  }
  EXPECT_FALSE(track.coast(last_fix + track.options().max_coast_ns + 1).has_value()) << "coasts at most max_coast";

  // The targets return 1.5 s after the last fix, the vehicle 3 cm from where it would be.
  const std::int64_t back = last_fix + 1'500'000'000;
  Pose fix = poseAt(day, back * 1e-9);
  fix.translation().x() += 0.03;
  const TrackCheck check = track.update(back, fix, kFixCovariance);
  EXPECT_EQ(check.decision, TrackDecision::kConsistent);
  EXPECT_EQ(check.since_fix_ns, back - last_fix);
  EXPECT_NEAR(check.correction_m, 0.03, 0.01);
  // The line's yaw rate from 15 fixes of 0.2° over 0.5 s is good to about 0.4°/s: 3σ over 1.5 s.
  EXPECT_LT(check.correction_rad, 0.03);
}

TEST(PoseTrack, NothingCoastsWithoutATrack) {
  PoseTrack track;
  EXPECT_FALSE(track.coast(kFrameNs).has_value());
}

TEST(PoseTrack, AnAirVehicleIsGatedOnAllSixDegreesOfFreedom) {
  TrackOptions options;
  options.planar = false;
  PoseTrack track(options);
  Matrix6 C = Matrix6::Identity() * 1e-6;
  Pose T = Pose::Identity();
  std::int64_t stamp = kFrameNs;
  for (int k = 0; k < 60; ++k, stamp += kFrameNs) {
    T.translation() = Eigen::Vector3d(0.01 * k, 0, 5);
    EXPECT_TRUE(isTaken(track.update(stamp, T, C).decision)) << k;
  }
  Pose tilted = T;
  tilted.translation().x() += 0.01;
  tilted.linear() = geometry::expSO3(Eigen::Vector3d(0.3, 0, 0));  // rolled 17°: planar gating would not see it
  EXPECT_EQ(track.update(stamp, tilted, C).decision, TrackDecision::kOutlier);
}

}  // namespace
}  // namespace daisy::localization
