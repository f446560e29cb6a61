// Geometry benchmarks with OpenCV 4.6 as the baseline, on the same random inputs, reporting accuracy.
//   BM_EstimateDecompose_*: 4-point homography + decomposition + choosing one solution.
//   BM_PlanarPose_*: the pose of one square target from its four corners.
#include <benchmark/benchmark.h>

#include <opencv2/calib3d.hpp>
#include <random>
#include <vector>

#include "geometry/homography_decomposition.hpp"
#include "geometry/plane_pose.hpp"
#include "geometry/rotation.hpp"

namespace {

using namespace daisy::geometry;

constexpr double kSigmaPx = 0.5;
constexpr int kScenes = 256;

double uniform(std::mt19937& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

/// Camera pose T_T_C facing the target plane z = 0 from `distance`, tilted by up to `tilt`.
Pose cameraFacing(std::mt19937& rng, double distance, double tilt) {
  Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                      yawRotation(uniform(rng, -M_PI, M_PI));
  const Eigen::Vector3d axis(uniform(rng, -1, 1), uniform(rng, -1, 1), 0);
  R = expSO3(uniform(rng, 0, tilt) * axis.normalized()) * R;
  Pose T = Pose::Identity();
  T.linear() = R;
  T.translation() = -distance * R.col(2);
  return T;
}

struct Scene {
  Eigen::Matrix3d K;
  Points2 corners_T;                 // square target, DESIGN.md order
  Points2 pixels_a, pixels_b;        // exact in a, noisy in b
  Eigen::Matrix3d R_b_a;
  Eigen::Vector3d t_b_a, n_a;        // t/d and the normal in a
  Pose T_b_T;                        // target in camera b (truth of the planar pose)
  std::vector<cv::Point2d> cv_a, cv_b;
  std::vector<cv::Point2f> cv_normalized_a, cv_normalized_b;  // what filterHomographyDecompByVisibleRefpoints takes
  std::vector<cv::Point3d> cv_object;
  cv::Matx33d cv_K;
};

bool inside(const Points2& p) {
  for (const auto& q : p)
    if (q.x() < 10 || q.y() < 10 || q.x() > 630 || q.y() > 470) return false;
  return true;
}

std::vector<Scene> makeScenes() {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, kSigmaPx);
  std::vector<Scene> scenes;
  while (static_cast<int>(scenes.size()) < kScenes) {
    Scene s;
    const double f = uniform(rng, 500, 900);
    s.K << f, 0, 320, 0, f, 240, 0, 0, 1;
    const double h = uniform(rng, 0.15, 0.3);
    s.corners_T = {{-h, h}, {h, h}, {h, -h}, {-h, -h}};
    const Pose T_T_a = cameraFacing(rng, uniform(rng, 1.0, 2.0), 0.5);
    const Pose T_T_b = cameraFacing(rng, uniform(rng, 1.0, 2.0), 0.5);
    const Pose T_a_T = T_T_a.inverse(), T_b_T = T_T_b.inverse();
    s.pixels_a.clear();
    s.pixels_b.clear();
    for (const auto& c : s.corners_T) {
      const Eigen::Vector3d p(c.x(), c.y(), 0);
      s.pixels_a.push_back((s.K * (T_a_T * p)).hnormalized());
      s.pixels_b.push_back((s.K * (T_b_T * p)).hnormalized() + Eigen::Vector2d(noise(rng), noise(rng)));
    }
    if (!inside(s.pixels_a) || !inside(s.pixels_b)) continue;
    Eigen::Vector3d n = T_a_T.linear().col(2);
    double d = n.dot(T_a_T.translation());
    if (d < 0) {
      n = -n;
      d = -d;
    }
    const Pose T_b_a = T_b_T * T_T_a;
    s.R_b_a = T_b_a.linear();
    s.t_b_a = T_b_a.translation() / d;
    if (s.t_b_a.norm() < 0.2 || std::abs(s.t_b_a.normalized().dot(n)) > 0.85) continue;  // non-degenerate
    s.n_a = n;
    s.T_b_T = T_b_T;
    for (size_t i = 0; i < 4; ++i) {
      s.cv_a.emplace_back(s.pixels_a[i].x(), s.pixels_a[i].y());
      s.cv_b.emplace_back(s.pixels_b[i].x(), s.pixels_b[i].y());
      s.cv_object.emplace_back(s.corners_T[i].x(), s.corners_T[i].y(), 0);
      const Eigen::Vector2d na = (s.K.inverse() * s.pixels_a[i].homogeneous()).hnormalized();
      const Eigen::Vector2d nb = (s.K.inverse() * s.pixels_b[i].homogeneous()).hnormalized();
      s.cv_normalized_a.emplace_back(static_cast<float>(na.x()), static_cast<float>(na.y()));
      s.cv_normalized_b.emplace_back(static_cast<float>(nb.x()), static_cast<float>(nb.y()));
    }
    s.cv_K = cv::Matx33d(s.K(0, 0), 0, s.K(0, 2), 0, s.K(1, 1), s.K(1, 2), 0, 0, 1);
    scenes.push_back(s);
  }
  return scenes;
}

const std::vector<Scene>& scenes() {
  static const std::vector<Scene> instance = makeScenes();
  return instance;
}

Eigen::Matrix3d toEigen(const cv::Mat& m) {
  Eigen::Matrix3d e;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) e(r, c) = m.at<double>(r, c);
  return e;
}

/// Accuracy of a chosen decomposition: rotation error (deg), |t - t_true| / |t_true|, and whether it
/// is the physical solution (normal within 10 deg of the truth).
struct Accuracy {
  double rotation_deg = 0, translation = 0, correct = 0;
  int count = 0;
  void add(const Scene& s, const Eigen::Matrix3d& R, const Eigen::Vector3d& t, const Eigen::Vector3d& n) {
    rotation_deg += rotationAngle(R * s.R_b_a.transpose()) * 180 / M_PI;
    translation += (t - s.t_b_a).norm() / s.t_b_a.norm();
    correct += n.dot(s.n_a) > std::cos(10 * M_PI / 180) ? 1 : 0;
    ++count;
  }
  void report(benchmark::State& state) const {
    state.counters["rot_err_deg"] = rotation_deg / count;
    state.counters["t_rel_err"] = translation / count;
    state.counters["correct_rate"] = correct / count;
  }
};

void BM_EstimateDecompose_Daisy(benchmark::State& state) {
  const auto& all = scenes();
  std::vector<Points2> m_a, m_b;
  for (const auto& s : all) {
    m_a.push_back(normalizedPoints(s.pixels_a, s.K));
    m_b.push_back(normalizedPoints(s.pixels_b, s.K));
  }
  Accuracy accuracy;
  size_t i = 0;
  DecompositionOptions options;
  for (auto _ : state) {
    const Scene& s = all[i % all.size()];
    const HomographyResult G = estimateHomography(s.pixels_a, s.pixels_b);
    options.normal_prior = Eigen::Vector3d::UnitZ();
    const HomographyDecomposition d =
        decomposeHomography(euclideanHomography(G.G, s.K, s.K), m_a[i % all.size()], m_b[i % all.size()], options);
    benchmark::DoNotOptimize(d.chosen);
    if (i < all.size() && d.chosen >= 0) accuracy.add(s, d.best().R, d.best().t, d.best().n);
    ++i;
  }
  accuracy.report(state);
}
BENCHMARK(BM_EstimateDecompose_Daisy);

void BM_EstimateDecompose_OpenCV(benchmark::State& state) {
  const auto& all = scenes();
  Accuracy accuracy;
  size_t i = 0;
  for (auto _ : state) {
    const Scene& s = all[i % all.size()];
    const cv::Mat G = cv::findHomography(s.cv_a, s.cv_b, 0);
    std::vector<cv::Mat> Rs, ts, ns;
    cv::decomposeHomographyMat(G, cv::Mat(s.cv_K), Rs, ts, ns);
    std::vector<int> visible;
    cv::filterHomographyDecompByVisibleRefpoints(Rs, ns, s.cv_normalized_a, s.cv_normalized_b, visible);
    // Choose as daisy does: the visible solution whose normal is closest to the optical axis.
    int best = -1;
    double best_z = -2;
    for (int k : visible) {
      const double z = ns[static_cast<size_t>(k)].at<double>(2) / cv::norm(ns[static_cast<size_t>(k)]);
      if (z > best_z) {
        best_z = z;
        best = k;
      }
    }
    benchmark::DoNotOptimize(best);
    if (i < all.size() && best >= 0) {
      const auto b = static_cast<size_t>(best);
      accuracy.add(s, toEigen(Rs[b]), Eigen::Vector3d(ts[b].at<double>(0), ts[b].at<double>(1), ts[b].at<double>(2)),
                   Eigen::Vector3d(ns[b].at<double>(0), ns[b].at<double>(1), ns[b].at<double>(2)));
    }
    ++i;
  }
  accuracy.report(state);
}
BENCHMARK(BM_EstimateDecompose_OpenCV);

struct PoseAccuracy {
  double translation_m = 0, rotation_deg = 0, iterations = 0;
  int count = 0;
  void add(const Scene& s, const Pose& T_C_T, int iterations_taken = 0) {
    iterations += iterations_taken;
    translation_m += (T_C_T.translation() - s.T_b_T.translation()).norm();
    rotation_deg += rotationAngle(T_C_T.linear() * s.T_b_T.linear().transpose()) * 180 / M_PI;
    ++count;
  }
  void report(benchmark::State& state) const {
    state.counters["t_err_mm"] = 1e3 * translation_m / count;
    state.counters["rot_err_deg"] = rotation_deg / count;
    if (iterations > 0) state.counters["iterations"] = iterations / count;
  }
};

void BM_PlanarPose_Daisy(benchmark::State& state) {
  const auto& all = scenes();
  PoseAccuracy accuracy;
  size_t i = 0;
  for (auto _ : state) {
    const Scene& s = all[i % all.size()];
    const PlanePoseResult result = estimatePlanePose(s.corners_T, s.pixels_b, s.K, kSigmaPx);
    benchmark::DoNotOptimize(result.T_C_T);
    if (i < all.size() && result.ok()) accuracy.add(s, result.T_C_T, result.iterations);
    ++i;
  }
  accuracy.report(state);
}
BENCHMARK(BM_PlanarPose_Daisy);

void BM_PlanarPose_OpenCVIppe(benchmark::State& state) {
  const auto& all = scenes();
  PoseAccuracy accuracy;
  size_t i = 0;
  for (auto _ : state) {
    const Scene& s = all[i % all.size()];
    cv::Mat rvec, tvec;
    cv::solvePnP(s.cv_object, s.cv_b, s.cv_K, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_IPPE_SQUARE);
    benchmark::DoNotOptimize(tvec.data);
    if (i < all.size()) {
      cv::Mat R;
      cv::Rodrigues(rvec, R);
      Pose T = Pose::Identity();
      T.linear() = toEigen(R);
      T.translation() << tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2);
      accuracy.add(s, T);
    }
    ++i;
  }
  accuracy.report(state);
}
BENCHMARK(BM_PlanarPose_OpenCVIppe);

}  // namespace

BENCHMARK_MAIN();
