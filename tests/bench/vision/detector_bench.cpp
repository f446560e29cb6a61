// Detector benchmarks at equal recall, daisy beside OpenCV's ArUco (DICT_APRILTAG_36h11) and libapriltag:
// - a rendered sequence: VGA grey, 4 AprilTags (shortest side 30..120 px), intensity noise sigma = 3, 48
//   frames of random layouts; each benchmark reports its detection rate and corner RMSE against the
//   renderer's truth (counters), so speed and accuracy are compared in one run;
// - a swaying sequence: the same camera swaying in front of 4 small tags (16..40 px, up to about 10 px a
//   frame, 48 frames: two periods, so the benchmark's loop over them is one smooth stream), for the
//   stream detector (half-size search plus full-resolution windows) against the whole-image search;
// - the real photographs of tests/data/real-photos (every image below it): each benchmark reports the
//   tags it finds of those libapriltag finds at full resolution (`recall`) and the ids it finds that
//   libapriltag does not (`other_ids`); tags within 3 px of the image border count neither way.
// ratios.py prints the speed ratios.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/aruco.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "vision/apriltag_detector.hpp"
#include "vision/detector_evaluation.hpp"
#include "vision/rectangle_detector.hpp"
#include "vision/stream_detector.hpp"
#include "libapriltag_reference.hpp"
#include "vision/renderer.hpp"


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

/// The swaying sequence (fixed seeds): one layout of 4 small tags, the camera swaying in front of it.
const Sequence& swayingSequence() {
  static const Sequence seq = [] {
    Sequence s;
    std::mt19937_64 rng(21);
    TargetLayoutParams layout;
    layout.count = 4;
    layout.min_side_px = 16;
    layout.max_side_px = 40;
    layout.margin_px = 40;
    RenderOptions options;
    options.intensity_sigma = 3.0;
    Renderer renderer(randomTargetLayout(s.camera, layout, rng), options);
    for (int i = 0; i < kFrames; ++i) {
      const double phase = 2.0 * M_PI * i / (kFrames / 2);
      daisy::geometry::Pose T_G_C = daisy::geometry::Pose::Identity();
      T_G_C.translation() = Eigen::Vector3d(0.3 * std::sin(phase), 0.15 * std::cos(phase), 0.0);
      T_G_C.rotate(Eigen::AngleAxisd(0.02 * std::sin(2 * phase), Eigen::Vector3d::UnitY()));
      s.frames.push_back(renderer.render(s.camera, T_G_C, 700 + static_cast<std::uint64_t>(i)));
    }
    return s;
  }();
  return seq;
}

/// Times `detect` over the sequence in order; scores the first pass and reports it as counters.
template <typename Detect>
void runDetector(benchmark::State& state, Detect detect, const Sequence& seq = sequence()) {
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

using daisy::vision::testing::LibAprilTagReference;

/// OpenCV's ArUco set for recall on the real photographs. Its defaults lose 12 of the 56 tags of the
/// dt-apriltags table photos; 8 px per cell and the smallest corner, border and marker distances find
/// all 56. Over every photograph no setting tried finds every tag: of 32 combinations (pixels per cell
/// 4 or 8, corner distance 0.05 or 0.01, perimeter 0.03 or 0.01, error correction 0.6 or 0.3, threshold
/// constant 7 or 3) the best, this one, finds 185 of the 223 (tags at the border aside), with 23 ids
/// libapriltag does not see.
cv::Ptr<cv::aruco::DetectorParameters> arucoTunedForRecall() {
  const auto params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  params->perspectiveRemovePixelPerCell = 8;
  params->minCornerDistanceRate = 0.01;
  params->minDistanceToBorder = 1;
  params->minMarkerDistanceRate = 0.01;
  params->adaptiveThreshConstant = 3;
  return params;
}

DetectionResult arucoDetect(const cv::Mat& image, const cv::Ptr<cv::aruco::DetectorParameters>& params) {
  static const auto dictionary = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11);
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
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
  const auto params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  runDetector(state, [&](const cv::Mat& image, const CameraModel&) { return arucoDetect(image, params); });
}

/// Baseline: OpenCV's ArUco with the settings tuned for recall on the real photographs.
void BM_Detect_OpenCVArucoTuned(benchmark::State& state) {
  const auto params = arucoTunedForRecall();
  runDetector(state, [&](const cv::Mat& image, const CameraModel&) { return arucoDetect(image, params); });
}

/// Baseline: libapriltag 3 at full resolution.
void BM_Detect_AprilTag3FullResolution(benchmark::State& state) {
  LibAprilTagReference detector(1.0f);
  runDetector(state, [&](const cv::Mat& image, const CameraModel&) { return detector.detect(image); });
}

/// Baseline: libapriltag 3 with decimate 2, one thread, its other defaults. Corners are converted to
/// DESIGN.md's order and OpenCV's pixel convention (libapriltag puts pixel centres at +0.5).
void BM_Detect_AprilTag3(benchmark::State& state) {
  LibAprilTagReference detector(2.0f);
  runDetector(state, [&](const cv::Mat& image, const CameraModel&) { return detector.detect(image); });
}

void BM_Sway_DaisyStream(benchmark::State& state) {
  StreamAprilTagDetector detector;
  runDetector(
      state, [&](const cv::Mat& image, const CameraModel& camera) { return detector.detect(image, camera); },
      swayingSequence());
}

void BM_Sway_DaisyWholeImage(benchmark::State& state) {
  AprilTagDetector detector;
  runDetector(
      state, [&](const cv::Mat& image, const CameraModel& camera) { return detector.detect(image, camera); },
      swayingSequence());
}

/// Baseline: libapriltag 3 at full resolution (what finds these tags) on the swaying sequence.
void BM_Sway_AprilTag3FullResolution(benchmark::State& state) {
  LibAprilTagReference detector(1.0f);
  runDetector(
      state, [&](const cv::Mat& image, const CameraModel&) { return detector.detect(image); }, swayingSequence());
}

/// The real photographs, grey, with the ids libapriltag finds in each at full resolution.
struct Photo {
  std::string name;
  cv::Mat grey;
  CameraModel camera;  // of the image's size; detection does not depend on the intrinsics here
  std::multiset<int> reference_ids;
  std::multiset<int> border_ids;  // tags libapriltag finds within 3 px of the border: counted neither way
};

const std::vector<Photo>& realPhotos() {
  static const std::vector<Photo> photos = [] {
    std::vector<Photo> out;
    LibAprilTagReference reference(1.0f);
    for (const auto& path : daisy::vision::testing::photographsUnder(DAISY_REAL_PHOTOS_DIR)) {
      Photo p;
      p.name = path.filename().string();
      p.grey = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
      if (p.grey.empty()) continue;
      p.camera = nominalCamera(p.grey.cols, p.grey.rows);
      for (const TargetDetection& d : reference.detect(p.grey).detections)
        (daisy::vision::testing::atImageBorder(d.corners_px, p.grey) ? p.border_ids : p.reference_ids).insert(d.id);
      out.push_back(std::move(p));
    }
    return out;
  }();
  return photos;
}

/// Times `detect` over the real photographs, one image per iteration; counts recall on the first pass.
template <typename Detect>
void runOnRealPhotos(benchmark::State& state, Detect detect) {
  const std::vector<Photo>& photos = realPhotos();
  if (photos.empty()) {
    state.SkipWithError("no photographs under " DAISY_REAL_PHOTOS_DIR);
    return;
  }
  int expected = 0, found = 0, other = 0;
  size_t i = 0;
  for (auto _ : state) {
    const Photo& photo = photos[i % photos.size()];
    DetectionResult result = detect(photo.grey, photo.camera);
    benchmark::DoNotOptimize(result);
    if (i < photos.size()) {
      std::multiset<int> left = photo.reference_ids, border = photo.border_ids;
      expected += static_cast<int>(left.size());
      for (const TargetDetection& d : result.detections) {
        const auto it = left.find(d.id);
        if (it == left.end()) {
          const auto at_border = border.find(d.id);
          if (at_border == border.end())
            ++other;
          else
            border.erase(at_border);
        } else {
          left.erase(it);
          ++found;
        }
      }
    }
    ++i;
  }
  state.counters["recall"] = expected ? static_cast<double>(found) / expected : 0.0;
  state.counters["tags_found"] = found;
  state.counters["tags_expected"] = expected;
  state.counters["other_ids"] = other;
  state.counters["images"] = static_cast<double>(photos.size());
}

void BM_RealPhotos_Daisy(benchmark::State& state) {
  AprilTagDetector detector;
  runOnRealPhotos(state, [&](const cv::Mat& image, const CameraModel& camera) { return detector.detect(image, camera); });
}

void BM_RealPhotos_OpenCVAruco(benchmark::State& state) {
  const auto params = arucoTunedForRecall();
  runOnRealPhotos(state, [&](const cv::Mat& image, const CameraModel&) { return arucoDetect(image, params); });
}

void BM_RealPhotos_AprilTag3(benchmark::State& state) {
  LibAprilTagReference detector(1.0f);
  runOnRealPhotos(state, [&](const cv::Mat& image, const CameraModel&) { return detector.detect(image); });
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
BENCHMARK(BM_Detect_OpenCVArucoTuned)->Unit(benchmark::kMillisecond)->MinTime(1.0)->MeasureProcessCPUTime();
BENCHMARK(BM_Detect_AprilTag3)->Unit(benchmark::kMillisecond)->MinTime(1.0)->MeasureProcessCPUTime();
BENCHMARK(BM_Detect_AprilTag3FullResolution)->Unit(benchmark::kMillisecond)->MinTime(1.0)->MeasureProcessCPUTime();
BENCHMARK(BM_Sway_DaisyStream)->Unit(benchmark::kMillisecond)->MinTime(1.0)->MeasureProcessCPUTime();
BENCHMARK(BM_Sway_DaisyWholeImage)->Unit(benchmark::kMillisecond)->MinTime(1.0)->MeasureProcessCPUTime();
BENCHMARK(BM_Sway_AprilTag3FullResolution)->Unit(benchmark::kMillisecond)->MinTime(1.0)->MeasureProcessCPUTime();
BENCHMARK(BM_RealPhotos_Daisy)->Unit(benchmark::kMillisecond)->MinTime(2.0)->MeasureProcessCPUTime();
BENCHMARK(BM_RealPhotos_OpenCVAruco)->Unit(benchmark::kMillisecond)->MinTime(2.0)->MeasureProcessCPUTime();
BENCHMARK(BM_RealPhotos_AprilTag3)->Unit(benchmark::kMillisecond)->MinTime(2.0)->MeasureProcessCPUTime();
BENCHMARK(BM_Detect_Rectangles)->Unit(benchmark::kMillisecond)->MinTime(1.0)->MeasureProcessCPUTime();
