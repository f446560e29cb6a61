// HomographyCore::processFrame() for one frame of the greenhouse aisle's forward camera seeing two overhead
// targets, beside its baseline in the same run: the bare geometry (two 4-point homographies and one
// decomposition per target) that processFrame() wraps.
//   BM_Process/ground, BM_Process/air: two calibrated targets, every candidate, the choice.
//   BM_ProcessUncalibrated: two targets seen but not calibrated (G_plane only).
//   BM_GeometryOnly: the baseline.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "geometry/homography_decomposition.hpp"
#include "geometry/rotation.hpp"
#include "geometry/target_corners.hpp"
#include "homography/homography_core.hpp"
#include "localization/site.hpp"
#include "runtime/ids.hpp"
#include "runtime/localization_messages.hpp"
#include "runtime/pose_message.hpp"

namespace {

using namespace daisy;
using namespace daisy::services::homography;

constexpr std::uint64_t kVehicle = 1, kCamera = 2;
constexpr double kSigmaPx = 0.05;  // the AprilTag detector's corner error at intensity sigma 3 is ~0.03 px

Pose makePose(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Pose T = Pose::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

localization::SiteTarget tag(std::uint32_t code, const Eigen::Vector3d& position, bool surveyed) {
  localization::SiteTarget t;
  t.info.name = "a" + std::to_string(code);
  t.info.family = "apriltag36h11";
  t.info.code = code;
  t.info.target_id = runtime::targetKey(t.info.family, code);
  t.info.width_m = t.info.height_m = 0.3;
  t.corners_T = geometry::targetCorners(0.3, 0.3);
  if (surveyed) t.surveyed_T_G_T = makePose(Eigen::Vector3d(1, -1, -1).asDiagonal(), position);
  return t;
}

Eigen::Matrix3d intrinsicMatrix(const msg::CameraInfo& info) {
  return localization::checkCamera(runtime::toCalibration(info)).camera.value().K;  // as the services take it
}

/// What the core is handed, converted from the messages once (as the node converts each sample).
struct Bench {
  std::vector<localization::SiteTarget> site;
  msg::CameraInfo info;
  std::vector<localization::FrameObservations> frames;
};

Bench makeBench(bool surveyed) {
  Bench b;
  b.site = {tag(0, {0.0, 0.0, 2.5}, surveyed), tag(1, {1.15, 0.0, 2.5}, surveyed)};
  b.info.camera_id = kCamera;
  b.info.vehicle_id = kVehicle;
  b.info.width_px = 640;
  b.info.height_px = 480;
  b.info.fx_px = b.info.fy_px = 560;
  b.info.cx_px = 320;
  b.info.cy_px = 240;
  const Eigen::Quaterniond q(0.6830127, -0.1830127, 0.1830127, -0.6830127);
  b.info.T_V_C.position_m = {0.15, 0, 0.5};
  b.info.T_V_C.quaternion_wxyz = {q.w(), q.x(), q.y(), q.z()};
  const Pose T_V_C = runtime::toPose(b.info.T_V_C);
  const Eigen::Matrix3d K = intrinsicMatrix(b.info);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> noise(0, kSigmaPx);
  while (b.frames.size() < 64) {
    const Pose T_G_C =
        makePose(geometry::yawRotation(0.1 * u(rng)), Eigen::Vector3d(-0.2 + 0.3 * u(rng), 0.2 * u(rng), 0)) *
        T_V_C;
    msg::FrameFeatures f;
    f.camera_id = kCamera;
    f.vehicle_id = kVehicle;
    bool ok = true;
    for (const auto& t : b.site) {
      const Pose T_G_T = makePose(Eigen::Vector3d(1, -1, -1).asDiagonal(),
                                  t.info.code == 0 ? Eigen::Vector3d(0, 0, 2.5) : Eigen::Vector3d(1.15, 0, 2.5));
      msg::TargetObservation o;
      o.target_id = t.info.target_id;
      o.family = t.info.family;
      o.code = t.info.code;
      for (std::size_t i = 0; i < 4; ++i) {
        const Eigen::Vector3d p_C = T_G_C.inverse() * T_G_T * t.corners_T[i];
        ok = ok && p_C.z() > 0.2;
        const Eigen::Vector2d p = (K * p_C).hnormalized();
        o.corners_px[2 * i] = p.x() + noise(rng);
        o.corners_px[2 * i + 1] = p.y() + noise(rng);
      }
      f.targets.push_back(o);
    }
    if (ok) b.frames.push_back(runtime::toFrameObservations(f));
  }
  return b;
}

void BM_Process(benchmark::State& state) {
  Bench b = makeBench(true);
  HomographyCoreOptions options;
  options.vehicle_id = kVehicle;
  options.ground_vehicle = state.range(0) == 1;
  HomographyCore core(options, b.site);
  core.setCamera(runtime::toCalibration(b.info));
  std::int64_t stamp = 1;
  std::size_t i = 0, chosen = 0, total = 0;
  for (auto _ : state) {
    auto& f = b.frames[i++ % b.frames.size()];
    f.stamp_ns = stamp++;
    const auto result = core.processFrame(f);
    for (const auto& e : result.estimates) chosen += e.homography.chosen_index >= 0;
    total += result.estimates.size();
    benchmark::DoNotOptimize(result.estimates.data());
  }
  state.counters["chosen_fraction"] = static_cast<double>(chosen) / static_cast<double>(total);
  state.SetLabel(options.ground_vehicle ? "ground" : "air");
}
BENCHMARK(BM_Process)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);

void BM_ProcessUncalibrated(benchmark::State& state) {
  Bench b = makeBench(false);
  HomographyCoreOptions options;
  options.vehicle_id = kVehicle;
  HomographyCore core(options, b.site);
  core.setCamera(runtime::toCalibration(b.info));
  std::int64_t stamp = 1;
  std::size_t i = 0;
  for (auto _ : state) {
    auto& f = b.frames[i++ % b.frames.size()];
    f.stamp_ns = stamp++;
    const auto result = core.processFrame(f);
    benchmark::DoNotOptimize(result.estimates.data());
  }
}
BENCHMARK(BM_ProcessUncalibrated)->Unit(benchmark::kMicrosecond);

void BM_GeometryOnly(benchmark::State& state) {
  const Bench b = makeBench(true);
  const Eigen::Matrix3d K = intrinsicMatrix(b.info), K_inv = K.inverse();
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& f = b.frames[i++ % b.frames.size()];
    for (std::size_t k = 0; k < f.targets.size(); ++k) {
      geometry::Points2 s(4), p(4), p_ref(4), m_ref(4), m_cur(4);
      const auto ref = localization::canonicalReferenceView(b.site[k].corners_T, K, 2.0).p_ref_px;
      for (std::size_t j = 0; j < 4; ++j) {
        s[j] = b.site[k].corners_T[j].head<2>();
        p[j] = f.targets[k].corners_px[j];
        p_ref[j] = ref[j];
        m_ref[j] = (K_inv * p_ref[j].homogeneous()).hnormalized();
        m_cur[j] = (K_inv * p[j].homogeneous()).hnormalized();
      }
      const auto plane = geometry::estimateHomography(s, p);
      const auto G = geometry::estimateHomography(p_ref, p);
      const auto d = geometry::decomposeHomography(K_inv * G.G * K, m_ref, m_cur);
      benchmark::DoNotOptimize(plane.G.data());
      benchmark::DoNotOptimize(d.chosen);
    }
  }
}
BENCHMARK(BM_GeometryOnly)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
