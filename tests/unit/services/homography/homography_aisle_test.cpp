// HomographyCore over the shipped greenhouse aisle (deploy/scenarios/greenhouse-aisle.json), both
// cameras, the whole run, every target in the image treated as calibrated at its true pose: exact
// corners give back every camera pose; with corner noise of the detector's size (0.05 px) the choice
// stays the better candidate, and the chosen free decomposition's error is measured (fusion refines it).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>
#include <vector>

#include "geometry/homography_decomposition.hpp"
#include "geometry/rotation.hpp"
#include "homography/homography_core.hpp"
#include "homography_test_support.hpp"
#include "localization/site.hpp"
#include "runtime/ids.hpp"
#include "runtime/pose_message.hpp"
#include "scenario/loader.hpp"
#include "scenario/truth.hpp"

namespace daisy::services::homography {
namespace {

struct RunStats {
  int estimates = 0, chosen = 0, planar_decided = 0;
  /// Choices where another visible candidate is nearer the true camera position by more than 1 cm.
  int worse_than_other = 0;
  double worst_loss_m = 0;
  std::vector<double> position_errors_m;
  std::vector<double> rotation_errors_rad;
  /// For comparison: the solution for the known normal n = (0, 0, 1) in Cref from the published H.
  std::vector<double> known_normal_errors_m;
};

RunStats runAisle(double sigma_px) {
  const auto loaded = scenario::loadScenario(DAISY_AISLE_SCENARIO);
  EXPECT_TRUE(loaded.ok()) << loaded.message();
  RunStats stats;
  if (!loaded.ok()) return stats;
  const scenario::Scenario& site = *loaded.scenario;
  const scenario::Vehicle& vehicle = site.vehicles.front();
  const auto targets = localization::siteTargets(site);
  HomographyCore core(coreOptionsFor(site, vehicle.id, 2.0), targets);
  for (std::size_t k = 0; k < site.targets.size(); ++k) {
    msg::TargetEstimate e;
    e.target_id = targets[k].info.target_id;
    e.source_id = 1;
    e.stamp_ns = 1;
    e.T_G_T = runtime::toMessage(site.targets[k].T_G_T);
    e.status = msg::TargetStatus::kCalibrated;
    e.revision = 1;
    EXPECT_EQ(testing::setTarget(core, e), MapRecordDecision::kAccepted);
  }
  for (const auto& camera : vehicle.cameras) {
    EXPECT_EQ(core.setCamera(localization::calibrationOf(runtime::stableId(camera.id), runtime::stableId(vehicle.id),
                                                         camera.id, camera.intrinsics, camera.T_V_C)),
              localization::CameraDecision::kAccepted);
  }
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0, sigma_px);
  const double end = vehicle.trajectory.back().t_s;
  for (int step = 0; step * 0.1 <= end; ++step) {
    const double t = step * 0.1;
    const auto truth = scenario::truthAt(site, t);
    const auto& vehicle_truth = truth.vehicles.front();
    for (std::size_t c = 0; c < vehicle.cameras.size(); ++c) {
      const auto& camera_truth = vehicle_truth.cameras[c];
      msg::FrameFeatures frame;
      frame.camera_id = runtime::stableId(vehicle.cameras[c].id);
      frame.vehicle_id = runtime::stableId(vehicle.id);
      frame.stamp_ns = 1'000'000'000 + step * 100'000'000LL;
      for (const auto& seen : camera_truth.targets) {
        if (!seen.inside_image || seen.min_side_px < 20) continue;
        msg::TargetObservation o;
        o.target_id = targets[seen.target_index].info.target_id;
        o.family = targets[seen.target_index].info.family;
        o.code = targets[seen.target_index].info.code;
        for (std::size_t i = 0; i < 4; ++i) {
          o.corners_px[2 * i] = seen.corners_px[i].x() + noise(rng);
          o.corners_px[2 * i + 1] = seen.corners_px[i].y() + noise(rng);
        }
        frame.targets.push_back(o);
      }
      for (const auto& e : testing::process(core, frame)) {
        ++stats.estimates;
        if (e.chosen_index < 0) continue;
        ++stats.chosen;
        if (e.choice_reason.rfind("planar constraint decided", 0) == 0) ++stats.planar_decided;
        const auto index = static_cast<std::size_t>(
            std::find_if(targets.begin(), targets.end(),
                         [&](const localization::SiteTarget& s) { return s.info.target_id == e.target_id; }) -
            targets.begin());
        const Pose T_G_C =
            site.targets[index].T_G_T * testing::cameraInTarget(e, static_cast<std::size_t>(e.chosen_index));
        const double error = (T_G_C.translation() - camera_truth.T_G_C.translation()).norm();
        {
          geometry::Points2 m_ref;
          for (const auto& corner : targets[index].corners_T)
            m_ref.emplace_back(corner.x() / 2.0, -corner.y() / 2.0);
          const Eigen::Matrix3d H =
              Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(e.H.data());
          const auto known = geometry::decomposeHomographyWithNormal(H, Eigen::Vector3d::UnitZ(), m_ref);
          Pose T_Ccur_Cref = Pose::Identity();
          T_Ccur_Cref.linear() = known.R;
          T_Ccur_Cref.translation() = 2.0 * known.t;
          const Pose T_known =
              site.targets[index].T_G_T * localization::canonicalReferenceCamera(2.0) * T_Ccur_Cref.inverse();
          stats.known_normal_errors_m.push_back(
              (T_known.translation() - camera_truth.T_G_C.translation()).norm());
        }
        stats.position_errors_m.push_back(error);
        for (std::size_t k = 0; k < e.candidates.size(); ++k) {
          if (!e.candidates[k].visible) continue;
          const Pose T_other = site.targets[index].T_G_T * testing::cameraInTarget(e, k);
          const double loss = error - (T_other.translation() - camera_truth.T_G_C.translation()).norm();
          stats.worst_loss_m = std::max(stats.worst_loss_m, loss);
          if (loss > 0.01) ++stats.worse_than_other;
        }
        stats.rotation_errors_rad.push_back(
            geometry::rotationAngle(T_G_C.linear().transpose() * camera_truth.T_G_C.linear()));
      }
    }
  }
  return stats;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

TEST(HomographyAisle, ExactCornersGiveEveryCameraPose) {
  const RunStats stats = runAisle(0.0);
  EXPECT_GT(stats.estimates, 500);
  EXPECT_EQ(stats.chosen, stats.estimates);
  EXPECT_LT(percentile(stats.position_errors_m, 1.0), 1e-9);
  EXPECT_LT(percentile(stats.rotation_errors_rad, 1.0), 1e-9);
  std::printf("exact: %d estimates, all chosen; worst position %.2e m, rotation %.2e rad\n", stats.estimates,
              percentile(stats.position_errors_m, 1.0), percentile(stats.rotation_errors_rad, 1.0));
}

TEST(HomographyAisle, DetectorSizedNoiseKeepsTheChoiceRight) {
  const RunStats stats = runAisle(0.05);
  EXPECT_EQ(stats.chosen, stats.estimates);
  EXPECT_EQ(stats.worse_than_other, 0) << "worst loss to another candidate " << stats.worst_loss_m << " m";
  const double p95 = percentile(stats.position_errors_m, 0.95),
               worst = percentile(stats.position_errors_m, 1.0);
  std::printf(
      "sigma 0.05 px: %d estimates, planar constraint decided %d, %d choices >1 cm worse than another "
      "candidate (worst by %.4f m); position error p50 %.4f p95 %.4f max %.4f m; rotation p95 %.4f rad\n",
      stats.estimates, stats.planar_decided, stats.worse_than_other, stats.worst_loss_m,
      percentile(stats.position_errors_m, 0.5), p95, worst, percentile(stats.rotation_errors_rad, 0.95));
  std::printf(
      "  for comparison, the known-normal solution from the same H: position error p50 %.4f p95 %.4f max "
      "%.4f m\n",
      percentile(stats.known_normal_errors_m, 0.5), percentile(stats.known_normal_errors_m, 0.95),
      percentile(stats.known_normal_errors_m, 1.0));
  // A free four-point decomposition of 60-200 px targets: centimetres (the fusion service refines).
  EXPECT_LT(p95, 0.15);
}

}  // namespace
}  // namespace daisy::services::homography
