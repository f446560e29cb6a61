// The greenhouse paper's section-4 pixels through the code the services run (the homography service's
// estimateTargetHomography, the fusion service's seedEstimate and chainTargets with its target map):
// cases II-IV give what daisy-paper-experiment prints, and what the paper's relations give when written
// out directly with common/geometry's greenhouse cases, to 1e-9.
#include <gtest/gtest.h>

#include "geometry/greenhouse_cases.hpp"
#include "geometry/target_corners.hpp"
#include "greenhouse_experiment.hpp"
#include "localization/seed_estimator.hpp"
#include "localization/target_chaining.hpp"
#include "localization/target_homography.hpp"

namespace daisy::localization {
namespace {

namespace gh = geometry::greenhouse;
using geometry::Points2;
using geometry::Points3;

constexpr double kMm = 1e-3;
constexpr double kTolerance = 1e-9;

Pose translation(double x_mm, double y_mm, double z_mm) {
  Pose T = Pose::Identity();
  T.translation() = kMm * Eigen::Vector3d(x_mm, y_mm, z_mm);
  return T;
}

struct PaperData {
  Eigen::Matrix3d A = (Eigen::Matrix3d() << 837.9826, 0, 318, 0, 771.3324, 247, 0, 0, 1).finished();  // (47)
  Pose T_F_R = translation(-152.4, 0, 0);                                                             // (48)
  Pose T_V_F = Pose::Identity();  // (51)-(52): x_fc = 0
  Pose T_V_R = T_V_F * T_F_R;
  Pose T_G_Fstar = translation(355, 244, 545);  // (49)
  double d_star = 545 * kMm;
  std::array<Eigen::Vector3d, 4> s = geometry::targetCorners(0.140, 0.096);  // s_1 = (-70, 48, 0) mm
  Points2 p_RF = {{425, 289}, {629, 288}, {631, 161}, {415, 152}};           // (50)
  Points2 p_F_star = {{311, 286}, {533, 287}, {535, 155}, {310, 150}};       // (56)
  Points2 p_R_star = {{14, 304}, {219, 306}, {217, 171}, {11, 177}};         // (62), (68)
  Points2 p_F = {{397, 306}, {608, 306}, {612, 179}, {400, 172}};            // (69)
};

RigCamera cameraOf(const PaperData& d, std::uint64_t id, const Pose& T_V_C) {
  geometry::CameraModel model;
  model.width_px = 640;
  model.height_px = 480;
  model.fx = d.A(0, 0);
  model.fy = d.A(1, 1);
  model.cx = d.A(0, 2);
  model.cy = d.A(1, 2);
  const CameraIntake intake = checkCamera(calibrationOf(id, 1, "paper", model, T_V_C));
  EXPECT_EQ(intake.decision, CameraDecision::kAccepted);
  return *intake.camera;
}

TargetView viewOf(std::uint64_t target_id, const Points2& pixels) {
  TargetView v;
  v.target_id = target_id;
  for (int k = 0; k < 4; ++k) {
    v.corners_px[k] = pixels[static_cast<std::size_t>(k)];
    v.covariances_px2[k] = Eigen::Matrix2d::Identity();  // integer pixels: σ of about 1 px
  }
  return v;
}

void expectSame(const Pose& a, const Eigen::Vector3d& t, const Eigen::Matrix3d& R, const char* what) {
  EXPECT_LT((a.translation() - t).norm(), kTolerance) << what;
  EXPECT_LT((a.linear() - R).norm(), kTolerance) << what;
}

TEST(PaperExperimentPath, ServicesCodeGivesThePaperExperimentsNumbers) {
  const PaperData d;
  const paper::ExperimentResult experiment = paper::runGreenhouseExperiment();
  ASSERT_EQ(experiment.cases.size(), 4u);
  const RigCamera forward = cameraOf(d, 1, d.T_V_F), reverse = cameraOf(d, 2, d.T_V_R);
  ASSERT_TRUE(forward.forward);
  ASSERT_FALSE(reverse.forward);
  const Points3 s(d.s.begin(), d.s.end());
  const ReferenceView reference =
      measuredReferenceView(d.p_RF, d.A, d.d_star, s, Eigen::Matrix3d::Identity());

  // The paper's relations written out with common/geometry alone (case I, then II-IV).
  const Pose T_G_RF = d.T_G_Fstar * reference.T_T_Cref;
  const gh::CameraMotion motion_F = gh::cameraMotionFromReference(d.p_RF, d.p_F_star, d.A, d.A, d.d_star);
  const gh::CameraMotion motion_R = gh::cameraMotionFromReference(d.p_RF, d.p_R_star, d.A, d.A, d.d_star);
  ASSERT_TRUE(motion_F.ok() && motion_R.ok());
  const Pose direct_II = gh::vehicleFromCamera(T_G_RF * motion_F.T_cur_ref.inverse(), d.T_V_F);
  const Pose direct_III_camera = T_G_RF * motion_R.T_cur_ref.inverse();
  Points3 m_R;
  for (const auto& m : reference.m_ref) m_R.push_back(motion_R.T_cur_ref * m);  // eq. (30)
  const Pose T_Fcam_Fstar = d.T_F_R * motion_R.T_cur_ref * reference.T_T_Cref.inverse();
  const gh::ChainedTarget direct_IV = gh::chainTargetFromVirtualPoints(gh::virtualCoordinates(m_R, d.T_F_R),
                                                                       d.p_F, d.A, d.T_G_Fstar, T_Fcam_Fstar);
  ASSERT_TRUE(direct_IV.ok());

  // Cases II and III through the homography service's and the fusion service's functions.
  constexpr std::uint64_t kFstar = 100, kF = 101;
  std::vector<Sighting> sightings;
  for (const bool use_forward : {true, false}) {
    const RigCamera& camera = use_forward ? forward : reverse;
    const TargetView view = viewOf(kFstar, use_forward ? d.p_F_star : d.p_R_star);
    const TargetHomography h = estimateTargetHomography(view, camera, d.s, d.T_G_Fstar, reference, false);
    ASSERT_EQ(h.choice, HomographyChoice::kChosen) << h.detail;
    Sighting sighting;
    sighting.camera = &camera;
    sighting.view = view;
    sighting.corners_T = d.s;
    sighting.localizer = mapping::Localizer{d.T_G_Fstar, Matrix6::Zero(), 0, false};
    sighting.homography = &h;
    sighting.reference = &reference;
    const SeedResult seed = seedEstimate({&sighting}, false, d.d_star);
    ASSERT_TRUE(seed.estimate);
    ASSERT_EQ(seed.estimate->sources.size(), 1u);
    EXPECT_EQ(seed.estimate->sources[0].paper_case, use_forward ? 2 : 3);
    const paper::CaseResult& printed = experiment.cases[use_forward ? 1 : 2];
    if (use_forward) {
      expectSame(seed.estimate->T_G_V, printed.decomposition, printed.R_decomposition, "case II, experiment");
      expectSame(seed.estimate->T_G_V, direct_II.translation(), direct_II.linear(), "case II, relations");
      continue;
    }
    // The paper reports the reverse camera for case III.
    const Pose T_G_R = seed.estimate->T_G_V * d.T_V_R;
    expectSame(T_G_R, printed.decomposition, printed.R_decomposition, "case III, experiment");
    expectSame(T_G_R, direct_III_camera.translation(), direct_III_camera.linear(), "case III, relations");

    // Case IV: the forward camera sees the new target F while the reverse camera localizes on F*; the
    // fusion's chaining fuses F's first observation into the map.
    const TargetHomography h_F =
        estimateTargetHomography(viewOf(kF, d.p_F), forward, d.s, std::nullopt, reference, false);
    ASSERT_EQ(h_F.choice, HomographyChoice::kNotCalibrated);
    sightings = {sighting};
    Sighting new_target;
    new_target.camera = &forward;
    new_target.view = viewOf(kF, d.p_F);
    new_target.corners_T = d.s;
    new_target.homography = &h_F;
    sightings.push_back(new_target);
    sightings[0].homography = &h;
    mapping::TargetMap map;
    map.addSurveyed(mapping::TargetInfo{kFstar, "F*", "colour", 0, 0.140, 0.096}, d.T_G_Fstar);
    map.addTarget(mapping::TargetInfo{kF, "F", "colour", 1, 0.140, 0.096});
    const ChainResult chained =
        chainTargets(map, sightings, {&sightings[0]}, *seed.estimate,
                     [](const std::vector<const Sighting*>&) { return std::nullopt; }, 1,
                     {Estimator::kSeed, CaseIVMethod::kVirtualPoints, 2.0, d.d_star});
    ASSERT_EQ(chained.changed_targets, std::vector<std::uint64_t>({kF}));
    const Pose& T_G_F = map.find(kF)->T_G_T;
    const paper::CaseResult& iv = experiment.cases[3];
    expectSame(T_G_F, iv.decomposition, iv.R_decomposition, "case IV, experiment");
    expectSame(T_G_F, direct_IV.T_G_F.translation(), direct_IV.T_G_F.linear(), "case IV, relations");
  }
}

}  // namespace
}  // namespace daisy::localization
