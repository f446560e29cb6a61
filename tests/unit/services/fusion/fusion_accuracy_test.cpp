/// The greenhouse aisle played in-process at the cameras' rate: render (vision::Renderer, the scenario's
/// noise) -> detect (vision::StreamAprilTagDetector, undistorted corners) -> homography core -> fusion core, for
/// the rig estimator and the seed method, each as the primary of its own fusion core (its own map), and
/// the goals asserted: position RMSE <= 2 cm, yaw RMSE <= 0.5 deg, every unknown target seen at
/// least 5 times chained within 3 cm of its truth. Prints the figures and the fusion core's time per
/// instant. DAISY_ACCURACY_STRIDE=N plays every N-th frame only (for quick looks; the bounds hold at 1).
/// The scenario's images are realistic (a colour camera's demosaicing, JPEG, shot noise): the rig
/// estimator meets the bounds; the seed method as primary does not yet (label acceptance).

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>

#include "fusion/fusion_core.hpp"
#include "fusion_test_support.hpp"
#include "geometry/rotation.hpp"
#include "homography/homography_core.hpp"
#include "runtime/detection_message.hpp"
#include "vision/renderer.hpp"
#include "vision/stream_detector.hpp"

namespace daisy::services::fusion {
namespace {

constexpr std::int64_t kEpoch = 1'700'000'000'000'000'000;
constexpr double kRadToDeg = 180.0 / M_PI;

struct Errors {
  double sum_position2 = 0, sum_yaw2 = 0, max_position = 0;
  int count = 0;
  void add(double position, double yaw) {
    sum_position2 += position * position;
    sum_yaw2 += yaw * yaw;
    max_position = std::max(max_position, position);
    ++count;
  }
  double positionRmse() const { return count ? std::sqrt(sum_position2 / count) : NAN; }
  double yawRmseDeg() const { return count ? std::sqrt(sum_yaw2 / count) * kRadToDeg : NAN; }
};

struct Pipeline {
  FusionCore fusion;
  homography::HomographyCore homography;
  Errors rig, seed, primary;
  std::vector<double> fusion_us;      ///< wall clock of poll() per instant
  std::vector<double> fusion_cpu_us;  ///< this thread's CPU time of the intake and poll() per instant
};

double threadCpuUs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::min<double>(v.size() - 1, std::floor(p * (v.size() - 1) + 0.5)))];
}

TEST(FusionAccuracy, GreenhouseAisleMeetsTheIssuesBounds) {
  const scenario::Scenario site = testing::loadOrDie("greenhouse-aisle.json");
  const scenario::Vehicle& vehicle = site.vehicles.at(0);
  int stride = 1;
  if (const char* s = std::getenv("DAISY_ACCURACY_STRIDE")) stride = std::max(1, std::atoi(s));

  vision::Renderer renderer(site.targets, vision::renderOptionsFrom(site.noise));
  std::map<std::string, vision::StreamAprilTagDetector> detectors;  // one per camera stream, as daisy-feature
  // DAISY_ACCURACY_PRIMARIES=rig,seed (the default) or one of them.
  std::vector<Estimator> primaries;
  const std::string wanted = std::getenv("DAISY_ACCURACY_PRIMARIES") ? std::getenv("DAISY_ACCURACY_PRIMARIES") : "rig,seed";
  if (wanted.find("rig") != std::string::npos) primaries.push_back(Estimator::kRig);
  if (wanted.find("seed") != std::string::npos) primaries.push_back(Estimator::kSeed);
  ASSERT_FALSE(primaries.empty()) << "DAISY_ACCURACY_PRIMARIES=" << wanted;
  std::vector<Pipeline> pipelines;
  for (Estimator primary : primaries) {
    pipelines.push_back(Pipeline{FusionCore(fusionOptionsFor(site, vehicle.id, primary), localization::siteTargets(site)),
                                 homography::HomographyCore(homography::coreOptionsFor(site, vehicle.id, 2.0),
                                                            localization::siteTargets(site)),
                                 {}, {}, {}, {}, {}});
    for (const auto& c : vehicle.cameras) {
      ASSERT_EQ(pipelines.back().fusion.onCameraInfo(testing::cameraInfo(vehicle, c)), localization::CameraDecision::kAccepted);
      pipelines.back().homography.setCamera(testing::cameraInfo(vehicle, c));
    }
  }

  const double rate_hz = vehicle.cameras.at(0).rate_hz;
  const double end_s = vehicle.trajectory.back().t_s;
  std::map<std::uint64_t, int> sightings;  // frames in which each target was detected
  std::vector<double> detect_ms;
  int frames = 0, instants = 0;
  for (int k = 0; k / rate_hz <= end_s; k += stride) {
    const double t = k / rate_hz;
    const std::int64_t stamp = kEpoch + static_cast<std::int64_t>(std::llround(t * 1e9));
    std::vector<localization::FrameObservations> frame_features;
    for (const auto& camera : vehicle.cameras) {
      const auto frame = renderer.render(vehicle, camera, t);
      const auto t0 = std::chrono::steady_clock::now();
      const auto detections = detectors[camera.id].detect(frame.image, camera.intrinsics);
      detect_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      ASSERT_TRUE(detections.ok()) << detections.reason;
      ++frames;
      msg::FrameFeatures f;
      f.camera_id = runtime::stableId(camera.id);
      f.vehicle_id = runtime::stableId(vehicle.id);
      f.stamp_ns = stamp;
      f.sequence_number = static_cast<std::uint64_t>(k);
      for (const auto& d : detections.detections) {
        const auto o = runtime::observationOf(d);  // as the feature service publishes it
        if (!o) continue;
        f.targets.push_back(*o);
        ++sightings[o->target_id];
      }
      frame_features.push_back(runtime::toFrameObservations(f));
    }
    ++instants;
    const Pose T_G_V_true = scenario::vehiclePoseAt(vehicle, t);
    for (auto& p : pipelines) {
      std::vector<localization::StampedHomography> homographies;
      for (const auto& f : frame_features) {
        for (auto& e : p.homography.processFrame(f).estimates) homographies.push_back(std::move(e));
      }
      const double cpu0 = threadCpuUs();
      for (const auto& f : frame_features) p.fusion.onFeatures(f, stamp);
      for (const auto& e : homographies) p.fusion.onHomography(e, stamp);
      const auto t0 = std::chrono::steady_clock::now();
      const auto results = p.fusion.poll(stamp);
      p.fusion_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
      p.fusion_cpu_us.push_back(threadCpuUs() - cpu0);
      for (const auto& r : results) {
        auto error = [&](const Pose& T) {
          return std::make_pair((T.translation() - T_G_V_true.translation()).norm(),
                                geometry::rotationAngle(T.linear() * T_G_V_true.linear().transpose()));
        };
        if (r.rig) {
          const auto [e_p, e_y] = error(r.rig->T_G_V);
          p.rig.add(e_p, e_y);
        }
        if (r.seed) {
          const auto [e_p, e_y] = error(r.seed->T_G_V);
          p.seed.add(e_p, e_y);
        }
        if (!r.poses.empty()) {
          const auto [e_p, e_y] = error(r.poses.front().estimate.T_G_V);
          p.primary.add(e_p, e_y);
        }
        for (auto id : r.changed_targets)
          if (auto e = testing::publishedEstimate(p.fusion, id, stamp)) p.homography.setTarget(id, runtime::toExternalEstimate(*e));
      }
    }
  }

  std::printf("greenhouse-aisle: %d instants, %d frames (stride %d); detection %.2f ms p50\n", instants, frames,
              stride, percentile(detect_ms, 0.5));
  for (const auto& p : pipelines) {
    const char* name = toString(p.fusion.options().primary);
    std::printf("primary %-4s: poses %d/%d; primary RMSE %.2f mm, %.3f deg (max %.2f mm) | rig %.2f mm %.3f deg (%d) | "
                "seed %.2f mm %.3f deg (%d); fusion per instant: wall p50 %.0f us, p99 %.0f us; CPU p50 %.0f us, p99 %.0f us\n",
                name, p.primary.count, instants, p.primary.positionRmse() * 1e3, p.primary.yawRmseDeg(),
                p.primary.max_position * 1e3, p.rig.positionRmse() * 1e3, p.rig.yawRmseDeg(), p.rig.count,
                p.seed.positionRmse() * 1e3, p.seed.yawRmseDeg(), p.seed.count, percentile(p.fusion_us, 0.5),
                percentile(p.fusion_us, 0.99), percentile(p.fusion_cpu_us, 0.5), percentile(p.fusion_cpu_us, 0.99));
    for (const auto& target : site.targets) {
      const auto id = testing::targetIdOf(target);
      const auto* e = p.fusion.map().find(id);
      ASSERT_NE(e, nullptr);
      const double error = (e->T_G_T.translation() - target.T_G_T.translation()).norm();
      std::printf("  %s %-10s seen %4d, observations %4d, depth %2d, sigma %.1f mm, error %.1f mm\n", target.id.c_str(),
                  mapping::toString(e->status), sightings[id], e->observation_count,
                  e->depth > 1000 ? -1 : e->depth, e->positionSigma() * 1e3, error * 1e3);
      if (target.surveyed || sightings[id] < 5) continue;
      EXPECT_TRUE(e->status == mapping::TargetStatus::kChained || e->status == mapping::TargetStatus::kCalibrated)
          << name << ": " << target.id << " seen " << sightings[id] << " times is " << mapping::toString(e->status);
      EXPECT_LT(error, 0.03) << name << ": " << target.id;
    }
    // Poses at (nearly) every instant.
    EXPECT_GT(p.primary.count, instants * 9 / 10) << name;
    EXPECT_LE(p.primary.positionRmse(), 0.02) << name;
    EXPECT_LE(p.primary.yawRmseDeg(), 0.5) << name;
  }
}

}  // namespace
}  // namespace daisy::services::fusion
