// Renderer benchmarks: VGA frames with 6 AprilTags fully in view (sides about 60-90 px, turned and in
// perspective).
// BM_Render_VGA6 is the goal figure (>= 150 frames/s on one core); the variants show what each
// option costs, and the two noise benchmarks compare the noise table with cv::randn on one frame.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <vector>

#include "vision/render_noise.hpp"
#include "vision/renderer.hpp"

namespace {

using daisy::geometry::CameraModel;
using daisy::geometry::Pose;
using daisy::scenario::Target;
using namespace daisy::vision;

CameraModel vgaCamera() {
  CameraModel camera;
  camera.width_px = 640;
  camera.height_px = 480;
  camera.fx = camera.fy = 600;
  camera.cx = 319.5;
  camera.cy = 239.5;
  return camera;
}

/// Six tags on a 3 x 2 grid 1.9 m in front of the camera (T_G_C = identity), each turned and tilted.
std::vector<Target> sixTags() {
  std::vector<Target> targets;
  for (int i = 0; i < 6; ++i) {
    Target t;
    t.id = "tag" + std::to_string(i);
    t.code = 10 + i;
    t.width_m = t.height_m = 0.20 + 0.02 * i;
    t.T_G_T = Pose::Identity();
    t.T_G_T.translation() = Eigen::Vector3d(-0.65 + 0.65 * (i % 3), -0.3 + 0.6 * (i / 3), 1.9);
    t.T_G_T.linear() = (Eigen::AngleAxisd(0.3 * (i - 2.5), Eigen::Vector3d::UnitY()) *
                        Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
                        Eigen::AngleAxisd(0.4 * i, Eigen::Vector3d::UnitZ()))
                           .toRotationMatrix();
    targets.push_back(t);
  }
  return targets;
}

void renderLoop(benchmark::State& state, const CameraModel& camera, const RenderOptions& options) {
  Renderer renderer(sixTags(), options);
  std::uint64_t frame = 0;
  std::size_t fully_visible = 0;
  for (auto _ : state) {
    RenderedFrame result = renderer.render(camera, Pose::Identity(), ++frame);
    fully_visible = 0;
    for (const RenderedTarget& target : result.targets) fully_visible += target.fully_visible ? 1 : 0;
    benchmark::DoNotOptimize(result.image.data);
  }
  state.SetItemsProcessed(state.iterations());  // items/s = frames/s
  state.counters["targets_fully_visible"] = static_cast<double>(fully_visible);
}

RenderOptions noisy() {
  RenderOptions options;
  options.intensity_sigma = 3.0;
  return options;
}

void BM_Render_VGA6(benchmark::State& state) { renderLoop(state, vgaCamera(), noisy()); }
BENCHMARK(BM_Render_VGA6)->Unit(benchmark::kMillisecond);

void BM_Render_VGA6_Bgr(benchmark::State& state) {
  RenderOptions options = noisy();
  options.format = PixelFormat::kBgr8;
  renderLoop(state, vgaCamera(), options);
}
BENCHMARK(BM_Render_VGA6_Bgr)->Unit(benchmark::kMillisecond);

void BM_Render_VGA6_Supersampling8(benchmark::State& state) {
  RenderOptions options = noisy();
  options.supersampling = 8;
  renderLoop(state, vgaCamera(), options);
}
BENCHMARK(BM_Render_VGA6_Supersampling8)->Unit(benchmark::kMillisecond);

void BM_Render_VGA6_Distorted(benchmark::State& state) {
  CameraModel camera = vgaCamera();
  camera.distortion = {-0.2, 0.05, 0.001, -0.001, 0};
  renderLoop(state, camera, noisy());
}
BENCHMARK(BM_Render_VGA6_Distorted)->Unit(benchmark::kMillisecond);

void BM_Render_VGA6_Blur(benchmark::State& state) {
  RenderOptions options = noisy();
  options.blur_sigma_px = 1.0;
  renderLoop(state, vgaCamera(), options);
}
BENCHMARK(BM_Render_VGA6_Blur)->Unit(benchmark::kMillisecond);

void BM_Render_VGA6_NoNoise(benchmark::State& state) { renderLoop(state, vgaCamera(), RenderOptions{}); }
BENCHMARK(BM_Render_VGA6_NoNoise)->Unit(benchmark::kMillisecond);

/// Noise alone on a VGA grey frame: the renderer's table with per-row random offsets...
void BM_Noise_Table_VGA(benchmark::State& state) {
  cv::Mat image(480, 640, CV_8UC1, cv::Scalar(128));
  const auto table = sharedNoiseTable(3.0, 1);
  std::uint64_t frame = 0;
  for (auto _ : state) {
    table->apply(image, 1.0, 0.0, ++frame);
    benchmark::DoNotOptimize(image.data);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Noise_Table_VGA)->Unit(benchmark::kMicrosecond);

/// ...and the obvious alternative, cv::randn into a float frame added with saturation.
void BM_Noise_Randn_VGA(benchmark::State& state) {
  cv::Mat image(480, 640, CV_8UC1, cv::Scalar(128));
  cv::Mat noise(480, 640, CV_16SC1);
  cv::RNG rng(1);
  for (auto _ : state) {
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 3.0);
    cv::add(image, noise, image, cv::noArray(), CV_8U);
    benchmark::DoNotOptimize(image.data);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Noise_Randn_VGA)->Unit(benchmark::kMicrosecond);

}  // namespace
