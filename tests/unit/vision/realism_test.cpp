// Are daisy's rendered images as hard as real ones? The same three measures on the real photographs
// (tests/data/real-photos) and on the shipped scenarios' rendered frames:
// - the corner sigma the detector reports for tags of 30 px and more (from its edge fits: what the image
//   noise, blur and anything else that bends an edge leave), scaled to a tag of 100 px a side;
// - the width of a tag's outer edge, 10% to 90% of the step from its black border to the white around it
//   (defocus, motion blur, JPEG), on tags of 48 px and more;
// - the image noise (Immerkaer's estimator: a Laplacian difference that cancels smooth shading).
// A shipped scenario may be harder than the photographs, not easier: its medians are at least half the
// photographs' (corner sigma at 100 px, noise) and their edges at least 0.7 as wide. Each photo set is
// printed too: they differ by 4x in corner sigma.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "scenario/loader.hpp"
#include "vision/apriltag_detector.hpp"
#include "vision/renderer.hpp"
#include "vision/tag_pose.hpp"
#include "libapriltag_reference.hpp"

namespace {

using daisy::geometry::CameraModel;
using namespace daisy::vision;

struct Measures {
  std::vector<double> corner_sigma_px, corner_sigma_100_px, side_px, edge_width_px, noise;
  int images = 0, tags = 0;
};

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

/// Immerkaer (1996): sigma = sqrt(pi / 2) / (6 (W - 2)(H - 2)) * sum |I * N|, N the Laplacian difference.
double imageNoise(const cv::Mat& grey) {
  const cv::Mat kernel = (cv::Mat_<double>(3, 3) << 1, -2, 1, -2, 4, -2, 1, -2, 1);
  cv::Mat response;
  cv::filter2D(grey, response, CV_64F, kernel, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  const cv::Rect inner(1, 1, grey.cols - 2, grey.rows - 2);
  return std::sqrt(M_PI / 2) * cv::sum(cv::abs(response(inner)))[0] / (6.0 * inner.area());
}

double bilinear(const cv::Mat& grey, const Eigen::Vector2d& p) {
  const int x = static_cast<int>(std::floor(p.x())), y = static_cast<int>(std::floor(p.y()));
  if (x < 0 || y < 0 || x + 1 >= grey.cols || y + 1 >= grey.rows) return NAN;
  const double fx = p.x() - x, fy = p.y() - y;
  const auto at = [&](int c, int r) { return static_cast<double>(grey.at<uint8_t>(r, c)); };
  return (1 - fy) * ((1 - fx) * at(x, y) + fx * at(x + 1, y)) + fy * ((1 - fx) * at(x, y + 1) + fx * at(x + 1, y + 1));
}

/// The 10-90% width of each outer edge's step at a few points along its middle [px]; the black border
/// and the quiet zone are each one cell (side / 8) wide.
void edgeWidths(const cv::Mat& grey, const TargetDetection& d, std::vector<double>& out) {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& c : d.corners_px) centre += c / 4;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d a = d.corners_px[k], b = d.corners_px[(k + 1) % 4];
    const double cell = (b - a).norm() / 8;
    Eigen::Vector2d normal(-(b - a).y(), (b - a).x());
    normal.normalize();
    if (normal.dot((a + b) / 2 - centre) < 0) normal = -normal;  // outward
    for (double s : {0.3, 0.4, 0.5, 0.6, 0.7}) {
      const Eigen::Vector2d p = a + s * (b - a);
      std::vector<double> profile;
      const double step = 0.1, reach = 0.8 * cell;
      for (double t = -reach; t <= reach + 1e-9; t += step) profile.push_back(bilinear(grey, p + t * normal));
      if (std::any_of(profile.begin(), profile.end(), [](double v) { return std::isnan(v); })) continue;
      const double dark = *std::min_element(profile.begin(), profile.begin() + static_cast<long>(profile.size() / 3));
      const double bright = *std::max_element(profile.end() - static_cast<long>(profile.size() / 3), profile.end());
      if (bright - dark < 30) continue;
      const auto crossing = [&](double level) -> double {
        for (size_t i = 1; i < profile.size(); ++i)
          if (profile[i] >= level && profile[i - 1] < level)
            return -reach + step * (static_cast<double>(i - 1) + (level - profile[i - 1]) / (profile[i] - profile[i - 1]));
        return NAN;
      };
      const double w = crossing(dark + 0.9 * (bright - dark)) - crossing(dark + 0.1 * (bright - dark));
      if (std::isfinite(w)) out.push_back(w);
    }
  }
}

void measure(const cv::Mat& grey, const CameraModel& camera, AprilTagDetector& detector, Measures& m) {
  const DetectionResult result = detector.detect(grey, camera);
  ++m.images;
  m.noise.push_back(imageNoise(grey));
  for (const TargetDetection& d : result.detections) {
    const double side = shortestSidePx(d.corners_px);
    // Corners from the refinement's own edge fits (AprilTagDetectorParams::small_tag_side_px); edge
    // profiles where the border and quiet zone are at least 6 px wide.
    if (!d.refined || side < 30) continue;
    ++m.tags;
    m.corner_sigma_px.push_back(meanCornerSigmaPx(d));
    m.corner_sigma_100_px.push_back(meanCornerSigmaPx(d) * std::sqrt(side / 100.0));
    m.side_px.push_back(side);
    if (side >= 48) edgeWidths(grey, d, m.edge_width_px);
  }
}

/// The photographs under `dir` (every set of tests/data/real-photos by default).
Measures realPhotos(const std::string& dir = DAISY_REAL_PHOTOS_DIR) {
  Measures m;
  AprilTagDetector detector;
  for (const auto& path : daisy::vision::testing::photographsUnder(dir)) {
    const cv::Mat grey = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
    measure(grey, nominalCamera(grey.cols, grey.rows), detector, m);
  }
  return m;
}

/// Every camera of the scenario at 24 instants over its vehicle's trajectory.
Measures rendered(const std::string& path) {
  const auto loaded = daisy::scenario::loadScenario(path);
  EXPECT_TRUE(loaded.ok()) << loaded.message();
  Measures m;
  if (!loaded.ok()) return m;
  const auto& site = *loaded.scenario;
  Renderer renderer(site.targets, renderOptionsFrom(site.noise));
  AprilTagDetector detector;
  for (const auto& vehicle : site.vehicles) {
    if (vehicle.trajectory.empty()) continue;
    const double t0 = vehicle.trajectory.front().t_s, t1 = vehicle.trajectory.back().t_s;
    for (const auto& camera : vehicle.cameras)
      for (int i = 0; i < 24; ++i) {
        const RenderedFrame frame = renderer.render(vehicle, camera, t0 + (t1 - t0) * (i + 0.5) / 24);
        cv::Mat grey = frame.image;
        if (grey.channels() == 3) cv::cvtColor(frame.image, grey, cv::COLOR_BGR2GRAY);
        measure(grey, camera.intrinsics, detector, m);
      }
  }
  return m;
}

/// "at 100 px": each tag's corner sigma times sqrt(side / 100 px), since an edge fit's sigma falls with the
/// square root of the edge's length: the measure of sets whose tags differ in size.
void print(const char* what, const Measures& m) {
  std::printf("%-28s %3d images %4d tags (median side %3.0f px): corner sigma %.3f px (at 100 px %.3f), edge width "
              "%.2f px (%zu edges), noise %.2f\n",
              what, m.images, m.tags, median(m.side_px), median(m.corner_sigma_px), median(m.corner_sigma_100_px),
              median(m.edge_width_px), m.edge_width_px.size(), median(m.noise));
}

TEST(Realism, ShippedScenariosAreNoKinderThanThePhotographs) {
  // Each set alone, then all of them.
  for (const auto& set : std::filesystem::directory_iterator(DAISY_REAL_PHOTOS_DIR))
    if (set.is_directory()) print(set.path().filename().c_str(), realPhotos(set.path().string()));
  const Measures real = realPhotos();
  print("real photographs", real);
  ASSERT_GE(real.tags, 60);
  // DAISY_REALISM_SCENARIOS=FILE,FILE,... measures other scenario files instead.
  std::vector<std::string> files;
  if (const char* list = std::getenv("DAISY_REALISM_SCENARIOS")) {
    std::stringstream in(list);
    for (std::string f; std::getline(in, f, ',');) files.push_back(f);
  } else {
    for (const char* name : {"greenhouse-aisle.json", "mothership.json"}) files.push_back(std::string(DAISY_SCENARIO_DIR) + "/" + name);
  }
  for (const std::string& file : files) {
    const Measures m = rendered(file);
    print(std::filesystem::path(file).filename().c_str(), m);
    ASSERT_GT(m.tags, 20) << file;
    EXPECT_GE(median(m.corner_sigma_100_px), 0.5 * median(real.corner_sigma_100_px))
        << file << ": corners kinder than real ones";
    EXPECT_GE(median(m.edge_width_px), 0.7 * median(real.edge_width_px)) << file << ": edges sharper than real ones";
    EXPECT_GE(median(m.noise), 0.5 * median(real.noise)) << file << ": less noise than real images";
  }
}

}  // namespace
