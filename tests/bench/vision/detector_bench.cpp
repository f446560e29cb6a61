// Detector benchmarks on one rendered sequence: VGA grey, 4 AprilTags (shortest side 30..120 px),
// intensity noise sigma = 3, 48 frames of random layouts. Each benchmark reports its detection rate and
// corner RMSE against the renderer's truth (counters), so speed and accuracy are compared in one run.
#include <benchmark/benchmark.h>

#include <opencv2/aruco.hpp>
#include <vector>

#include "vision/apriltag_detector.hpp"
#include "vision/detector_evaluation.hpp"
#include "vision/rectangle_detector.hpp"
#include "vision/renderer.hpp"

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
}

namespace {

using daisy::geometry::CameraModel;
using namespace daisy::vision;

constexpr int kFrames = 48;

CameraModel vgaCamera() {
  CameraModel camera;
  camera.width_px = 640;
  camera.height_px = 480;
  camera.fx = camera.fy = 600;
  camera.cx = 319.5;
  camera.cy = 239.5;
  return camera;
}

struct Sequence {
  CameraModel camera = vgaCamera();
  std::vector<RenderedFrame> frames;
};

/// The shared sequence: each frame a new random layout of 4 tags (fixed seeds: the same in every run).
const Sequence& sequence() {
  static const Sequence seq = [] {
    Sequence s;
    TargetLayoutParams layout;
    layout.count = 4;
    layout.min_side_px = 30;
    layout.max_side_px = 120;
    RenderOptions options;
    options.intensity_sigma = 3.0;
    s.frames = renderRandomFrames(s.camera, layout, options, kFrames, 2024);
    return s;
  }();
  return seq;
}

/// Times `detect` over the sequence; scores the first pass and reports it as counters.
template <typename Detect>
void runDetector(benchmark::State& state, Detect detect) {
  const Sequence& seq = sequence();
  std::vector<DetectionResult> first_pass;
  size_t i = 0;
  for (auto _ : state) {
    const RenderedFrame& frame = seq.frames[i % seq.frames.size()];
    DetectionResult result = detect(frame.image, seq.camera);
    benchmark::DoNotOptimize(result);
    if (first_pass.size() < seq.frames.size()) first_pass.push_back(std::move(result));
    ++i;
  }
  DetectionScore score;
  for (size_t f = 0; f < first_pass.size(); ++f) scoreFrame(seq.frames[f], first_pass[f], score);
  state.counters["detection_rate"] = score.detectionRate();
  state.counters["corner_rmse_px"] = score.cornerRmsePx();
  state.counters["max_corner_error_px"] = score.max_error_px;
  state.counters["false_detections"] = score.false_detections;
  state.counters["scored_frames"] = score.frames;
}

void BM_Detect_Daisy(benchmark::State& state) {
  AprilTagDetector detector;
  runDetector(state, [&](const cv::Mat& image, const CameraModel& camera) { return detector.detect(image, camera); });
}

void BM_Detect_DaisyArucoBackend(benchmark::State& state) {
  AprilTagDetectorParams params;
  params.backend = AprilTagDetectorParams::Backend::kOpenCVAruco;
  AprilTagDetector detector(params);
  runDetector(state, [&](const cv::Mat& image, const CameraModel& camera) { return detector.detect(image, camera); });
}

/// Baseline: OpenCV 4.6 detectMarkers with default parameters and sub-pixel corner refinement.
void BM_Detect_OpenCVAruco(benchmark::State& state) {
  const auto dictionary = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11);
  const auto params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  runDetector(state, [&](const cv::Mat& image, const CameraModel&) {
    cv::aruco::detectMarkers(image, dictionary, corners, ids, params);
    DetectionResult result;
    for (size_t m = 0; m < ids.size(); ++m) {
      TargetDetection d;
      d.id = ids[m];
      for (int k = 0; k < 4; ++k) {
        d.corners_px[k] = {corners[m][k].x, corners[m][k].y};
        d.corner_covariances_px2[k].setIdentity();
      }
      result.detections.push_back(d);
    }
    return result;
  });
}

/// Baseline: libapriltag 3 with decimate 2, one thread, its other defaults. Corners are converted to
/// DESIGN.md's order and OpenCV's pixel convention (libapriltag puts pixel centres at +0.5).
void BM_Detect_AprilTag3(benchmark::State& state) {
  apriltag_family_t* family = tag36h11_create();
  apriltag_detector_t* detector = apriltag_detector_create();
  apriltag_detector_add_family(detector, family);
  detector->quad_decimate = 2.0f;
  detector->nthreads = 1;
  runDetector(state, [&](const cv::Mat& image, const CameraModel&) {
    image_u8_t im{image.cols, image.rows, static_cast<int32_t>(image.step[0]), const_cast<uint8_t*>(image.data)};
    zarray_t* found = apriltag_detector_detect(detector, &im);
    DetectionResult result;
    for (int m = 0; m < zarray_size(found); ++m) {
      apriltag_detection_t* det = nullptr;
      zarray_get(found, m, &det);
      TargetDetection d;
      d.id = det->id;
      static constexpr int kFromLibAprilTag[4] = {1, 0, 3, 2};
      for (int k = 0; k < 4; ++k) {
        d.corners_px[k] = {det->p[kFromLibAprilTag[k]][0] - 0.5, det->p[kFromLibAprilTag[k]][1] - 0.5};
        d.corner_covariances_px2[k].setIdentity();
      }
      result.detections.push_back(d);
    }
    apriltag_detections_destroy(found);
    return result;
  });
  apriltag_detector_destroy(detector);
  tag36h11_destroy(family);
}

/// The coloured rectangle detector on its own BGR sequence: 4 rectangles (shortest side 30..100 px), sigma 3.
void BM_Detect_Rectangles(benchmark::State& state) {
  static const std::vector<RenderedFrame> frames = [] {
    TargetLayoutParams layout;
    layout.family = daisy::scenario::TargetFamily::kRectangle;
    layout.min_side_px = 30;
    layout.max_side_px = 100;
    RenderOptions options;
    options.format = PixelFormat::kBgr8;
    options.intensity_sigma = 3.0;
    return renderRandomFrames(vgaCamera(), layout, options, kFrames, 2025);
  }();
  const CameraModel camera = vgaCamera();
  RectangleDetector detector;
  std::vector<DetectionResult> first_pass;
  size_t i = 0;
  for (auto _ : state) {
    DetectionResult result = detector.detect(frames[i % frames.size()].image, camera);
    benchmark::DoNotOptimize(result);
    if (first_pass.size() < frames.size()) first_pass.push_back(std::move(result));
    ++i;
  }
  DetectionScore score;
  for (size_t f = 0; f < first_pass.size(); ++f) scoreFrame(frames[f], first_pass[f], score);
  state.counters["detection_rate"] = score.detectionRate();
  state.counters["corner_rmse_px"] = score.cornerRmsePx();
  state.counters["false_detections"] = score.false_detections;
}

}  // namespace

// OpenCV's detectMarkers runs parallel loops: CPU time is that of the whole process, so the columns
// compare total work (CPU) and latency (Time) alike.
BENCHMARK(BM_Detect_Daisy)->Unit(benchmark::kMillisecond)->MinTime(1.0)->MeasureProcessCPUTime();
BENCHMARK(BM_Detect_DaisyArucoBackend)->Unit(benchmark::kMillisecond)->MinTime(1.0)->MeasureProcessCPUTime();
BENCHMARK(BM_Detect_OpenCVAruco)->Unit(benchmark::kMillisecond)->MinTime(1.0)->MeasureProcessCPUTime();
BENCHMARK(BM_Detect_AprilTag3)->Unit(benchmark::kMillisecond)->MinTime(1.0)->MeasureProcessCPUTime();
BENCHMARK(BM_Detect_Rectangles)->Unit(benchmark::kMillisecond)->MinTime(1.0)->MeasureProcessCPUTime();
