#include "greenhouse_experiment.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>
#include <string>

#include "geometry/greenhouse_cases.hpp"
#include "geometry/plane_pose.hpp"
#include "geometry/rotation.hpp"
#include "geometry/target_corners.hpp"
#include "localization/seed_estimator.hpp"
#include "localization/target_chaining.hpp"
#include "localization/target_homography.hpp"

namespace daisy::paper {
namespace {

using geometry::Points2;
using geometry::Points3;
using geometry::Pose;
namespace gh = geometry::greenhouse;

constexpr double kMm = 1e-3;
/// Pixel noise assumed for the least-squares weights (the paper's pixels are integers).
constexpr double kSigmaPx = 1.0;

Eigen::Matrix3d intrinsics() {  // eq. (47)
  Eigen::Matrix3d A;
  A << 837.9826, 0, 318, 0, 771.3324, 247, 0, 0, 1;
  return A;
}

Pose translation(double x_mm, double y_mm, double z_mm) {
  Pose T = Pose::Identity();
  T.translation() = kMm * Eigen::Vector3d(x_mm, y_mm, z_mm);
  return T;
}

Eigen::Matrix3d matrix(std::initializer_list<double> rows) {
  Eigen::Matrix3d M;
  auto it = rows.begin();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) M(r, c) = *it++;
  return M;
}

double angleDeg(const Eigen::Matrix3d& R) { return geometry::rotationAngle(R) * 180 / M_PI; }

/// A camera with the paper's intrinsics mounted at T_V_C, through the services' camera intake.
localization::RigCamera paperCamera(const Eigen::Matrix3d& A, const Pose& T_V_C) {
  geometry::CameraModel model;
  model.width_px = 640;
  model.height_px = 480;
  model.fx = A(0, 0);
  model.fy = A(1, 1);
  model.cx = A(0, 2);
  model.cy = A(1, 2);
  return *localization::checkCamera(localization::calibrationOf(0, 0, "paper", model, T_V_C)).camera;
}

localization::TargetView paperView(const Points2& pixels) {
  localization::TargetView view;
  for (int k = 0; k < 4; ++k) {
    view.corners_px[k] = pixels[static_cast<std::size_t>(k)];
    view.covariances_px2[k] = kSigmaPx * kSigmaPx * Eigen::Matrix2d::Identity();
  }
  return view;
}

}  // namespace

double CaseResult::decomposition_rotation_error_deg() const { return angleDeg(R_decomposition); }
double CaseResult::planar_rotation_error_deg() const { return angleDeg(R_planar); }

ExperimentResult runGreenhouseExperiment() {
  const Eigen::Matrix3d A = intrinsics();
  // Eq. (48): R_RF = I and x_fRF = (152.4, 0, 0) mm. Eq. (39), m̄*' = R_RFᵀ (m̄*_R - x_fRF), makes the
  // forward camera 152.4 mm ahead of the reverse one: T_F_R = (I, -x_fRF).
  const Pose T_F_R = translation(-152.4, 0, 0);
  // (51)-(52) imply x_fc = 0: the vehicle's origin is the forward camera's.
  const Pose T_V_F = Pose::Identity();
  const Pose T_V_R = T_V_F * T_F_R;
  const Pose T_G_Fstar = translation(355, 244, 545);  // eq. (49), R*_G = I
  const double d_star = 545 * kMm;                    // eq. (17): z*_G - z_c
  // s_1 = (-70, 48, 0) mm follows from (51)-(52); the others complete the 140 x 96 mm rectangle.
  const Points3 s = {kMm * Eigen::Vector3d(-70, 48, 0), kMm * Eigen::Vector3d(70, 48, 0),
                     kMm * Eigen::Vector3d(70, -48, 0), kMm * Eigen::Vector3d(-70, -48, 0)};
  const Points2 p_RF = {{425, 289}, {629, 288}, {631, 161}, {415, 152}};  // eq. (50)
  const Points2 p_F_star = {{311, 286}, {533, 287}, {535, 155}, {310, 150}};  // eq. (56)
  const Points2 p_R_star = {{14, 304}, {219, 306}, {217, 171}, {11, 177}};  // eqs. (62), (68)
  const Points2 p_F = {{397, 306}, {608, 306}, {612, 179}, {400, 172}};  // eq. (69)

  ExperimentResult result;
  const auto addCase = [&](const char* name, const char* compared, Eigen::Vector3d paper_mm,
                           const Eigen::Matrix3d& R_paper, Eigen::Vector3d truth_mm) -> CaseResult& {
    CaseResult c;
    c.name = name;
    c.compared = compared;
    c.paper = kMm * paper_mm;
    c.truth = kMm * truth_mm;
    c.R_paper = R_paper;
    c.decomposition = c.planar = Eigen::Vector3d::Constant(NAN);
    c.R_decomposition = c.R_planar = Eigen::Matrix3d::Constant(NAN);
    result.cases.push_back(c);
    return result.cases.back();
  };

  // The reference view, eqs. (17), (1), (18)-(19) with R*_RF = I: the seed method's reference for II-IV.
  const localization::ReferenceView reference =
      localization::measuredReferenceView(p_RF, A, d_star, s, Eigen::Matrix3d::Identity());
  const Points3& m_RF = reference.m_ref;
  const Pose T_RF_Fstar = reference.T_T_Cref.inverse();
  const Pose T_G_RF = T_G_Fstar * T_RF_Fstar.inverse();
  std::array<Eigen::Vector3d, 4> corners_T;
  std::copy(s.begin(), s.end(), corners_T.begin());
  // The decomposition pipeline runs the services' functions: the homography service's
  // estimateTargetHomography against this reference view (no planar constraint), the fusion service's
  // seed estimate (cases II and III) and case IV chaining.
  const localization::RigCamera forward_camera = paperCamera(A, T_V_F), reverse_camera = paperCamera(A, T_V_R);
  const auto seedOf = [&](const localization::RigCamera& camera, const Points2& p_cur,
                          std::optional<localization::VehicleEstimate>& estimate, std::string& failure) {
    localization::Sighting sighting;
    sighting.camera = &camera;
    sighting.view = paperView(p_cur);
    sighting.corners_T = corners_T;
    sighting.localizer = mapping::Localizer{T_G_Fstar, mapping::Matrix6::Zero(), 0, false};
    sighting.reference = &reference;
    const localization::TargetHomography h =
        localization::estimateTargetHomography(sighting.view, camera, corners_T, T_G_Fstar, reference, false);
    sighting.homography = &h;
    estimate = localization::seedEstimate({&sighting}, false, d_star).estimate;
    if (!estimate) failure = h.detail;
  };
  Points3 m_RF_in_G;
  for (const auto& m : m_RF) m_RF_in_G.push_back(T_G_RF * m);

  // Case I: the surveyed target in the reference view.
  {
    CaseResult& c = addCase("I", "vehicle", {215.2561, 262.6135, 0}, Eigen::Matrix3d::Identity(), {215, 262, 0});
    Points2 s_plane;
    for (const auto& p : s) s_plane.push_back(p.head<2>());
    const auto plane = geometry::estimatePlanePose(s_plane, p_RF, A, kSigmaPx);
    std::vector<geometry::PoseObservation> observations;
    for (size_t i = 0; i < s.size(); ++i) {
      geometry::PoseObservation o;
      o.K = A;
      o.T_camera = T_V_F;
      o.point = T_G_Fstar * s[i];
      o.pixel_px = p_RF[i];
      o.covariance_px = kSigmaPx * kSigmaPx * Eigen::Matrix2d::Identity();
      observations.push_back(o);
    }
    const auto planar = geometry::estimateBodyPose(observations, geometry::planarPose(gh::vehicleFromCamera(T_G_RF, T_V_F)),
                                                   geometry::PoseModel::kPlanar3Dof);
    c.ok = plane.ok() && planar.ok();
    if (!c.ok) c.failure = std::string(geometry::toString(plane.status)) + " / " + geometry::toString(planar.status);
    const Pose T_G_V = gh::vehicleFromCamera(T_G_Fstar * plane.T_C_T.inverse(), T_V_F);
    c.decomposition = T_G_V.translation();
    c.R_decomposition = T_G_V.linear();
    c.planar = planar.T_G_B.translation();
    c.R_planar = planar.T_G_B.linear();
  }

  // Cases II and III: the surveyed target seen again by the forward, then the reverse camera.
  Pose T_R_RF_decomposition = Pose::Identity(), T_R_RF_planar = Pose::Identity();
  localization::VehicleEstimate case_iii_seed;
  for (int k = 0; k < 2; ++k) {
    const bool forward = k == 0;
    CaseResult& c = forward ? addCase("II", "vehicle", {297.6723, 264.8610, 4.3637},
                                      matrix({0.9973, 0.0172, 0.0170, -0.0165, 0.9996, -0.0219, -0.0174, 0.0218, 0.9972}),
                                      {292, 262, 0})
                            : addCase("III", "reverse camera", {480.8930, 273.8639, 9.5768},
                                      matrix({0.9986, 0.0943, 0.0773, -0.0944, 0.9955, -0.0186, -0.0787, 0.0115, 1.0030}),
                                      {493, 262, 0});
    const Points2& p_cur = forward ? p_F_star : p_R_star;
    const Pose& T_V_C = forward ? T_V_F : T_V_R;
    std::optional<localization::VehicleEstimate> seed;
    std::string failure;
    seedOf(forward ? forward_camera : reverse_camera, p_cur, seed, failure);
    const Pose T_G_C_decomposition = seed ? seed->T_G_V * T_V_C : Pose::Identity();
    const Pose T_ref_cur = T_G_RF.inverse() * T_G_C_decomposition;
    const auto planar = gh::planarCameraMotionFromReference(m_RF, p_cur, A, kSigmaPx, seed ? T_ref_cur : Pose::Identity());
    c.ok = seed && planar.ok();
    if (!c.ok) c.failure = seed ? geometry::toString(planar.status) : failure;
    const Pose T_G_C_planar = T_G_RF * planar.T_G_B;
    // The paper reports the vehicle for case II and, in (64) and (66), the reverse camera for case III.
    const Pose compared_decomposition = forward ? gh::vehicleFromCamera(T_G_C_decomposition, T_V_C) : T_G_C_decomposition;
    const Pose compared_planar = forward ? gh::vehicleFromCamera(T_G_C_planar, T_V_C) : T_G_C_planar;
    c.decomposition = compared_decomposition.translation();
    c.R_decomposition = compared_decomposition.linear();
    c.planar = compared_planar.translation();
    c.R_planar = compared_planar.linear();
    if (!forward) {
      T_R_RF_decomposition = T_ref_cur.inverse();
      if (seed) case_iii_seed = *seed;
      T_R_RF_planar = planar.T_G_B.inverse();
      result.case_iii_vehicle_planar = gh::vehicleFromCamera(T_G_C_planar, T_V_C).translation();
    }
  }

  // Case IV: the reverse camera sees F*, the forward camera a new target F (same s_i).
  {
    CaseResult& c = addCase("IV", "new target", {748.6373, 259.6168, 531.9755},
                            matrix({1.0683, -0.0816, -0.0249, 0.0885, 0.9967, 0.0026, 0.0246, -0.0063, 1.0720}),
                            {766, 244, 549});
    const auto chainFrom = [&](const Pose& T_R_RF, Points3& virtual_points, Pose& T_Fcam_Fstar) {
      Points3 m_R;
      for (const auto& m : m_RF) m_R.push_back(T_R_RF * m);  // eq. (30)
      virtual_points = gh::virtualCoordinates(m_R, T_F_R);   // eq. (39)
      T_Fcam_Fstar = T_F_R * T_R_RF * T_RF_Fstar;
    };
    Points3 virtual_planar;
    Pose T_Fcam_Fstar_planar;
    chainFrom(T_R_RF_planar, virtual_planar, T_Fcam_Fstar_planar);
    // Case IV as the fusion service chains it, from case III's vehicle pose.
    localization::Sighting new_target;
    new_target.camera = &forward_camera;
    new_target.view = paperView(p_F);
    new_target.corners_T = corners_T;
    const localization::TargetPose chained =
        localization::caseIVTargetPose(new_target, case_iii_seed.T_G_V, T_G_Fstar, reference);
    Pose initial = T_G_Fstar;
    initial.translation() = chained.T_G_T ? chained.T_G_T->translation() : T_G_Fstar.translation();
    const Pose T_G_Fcam_planar = T_G_Fstar * T_Fcam_Fstar_planar.inverse();
    const auto planar =
        gh::planarChainTarget(virtual_planar, p_F, A, T_G_Fcam_planar, T_Fcam_Fstar_planar, initial, kSigmaPx);
    c.ok = chained.T_G_T && planar.ok();
    if (!c.ok) c.failure = chained.T_G_T ? geometry::toString(planar.status) : localization::toString(*chained.failure);
    const Pose T_G_F = chained.T_G_T.value_or(Pose::Identity());
    c.decomposition = T_G_F.translation();
    c.R_decomposition = T_G_F.linear();
    c.planar = planar.T_G_B.translation();
    c.R_planar = planar.T_G_B.linear();
  }
  return result;
}

std::string formatExperiment(const ExperimentResult& result) {
  std::ostringstream out;
  char line[512];
  out << "Greenhouse paper, section 4: positions in G (mm); errors against the paper's measured truth\n";
  std::snprintf(line, sizeof line, "%-4s %-15s %-26s %-26s %-26s %-22s %9s %9s %9s %9s %9s\n", "case", "position of",
                "paper", "ours: decomposition", "ours: planar", "measured truth", "err paper", "err dec", "err plan",
                "rot dec", "rot plan");
  out << line;
  const auto v = [](const Eigen::Vector3d& p) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "(%6.1f, %6.1f, %6.1f)", 1e3 * p.x(), 1e3 * p.y(), 1e3 * p.z());
    return std::string(buffer);
  };
  for (const CaseResult& c : result.cases) {
    std::snprintf(line, sizeof line, "%-4s %-15s %-26s %-26s %-26s %-22s %7.1fmm %7.1fmm %7.1fmm %7.2fdeg %6.2fdeg\n",
                  c.name.c_str(), c.compared.c_str(), v(c.paper).c_str(), v(c.decomposition).c_str(),
                  v(c.planar).c_str(), v(c.truth).c_str(), 1e3 * c.paper_error_m(), 1e3 * c.decomposition_error_m(),
                  1e3 * c.planar_error_m(), c.decomposition_rotation_error_deg(), c.planar_rotation_error_deg());
    out << line;
    if (!c.ok) out << "     failed: " << c.failure << "\n";
  }
  std::snprintf(line, sizeof line,
                "Case III: the paper's (64) and (66) are the reverse camera's position (its eq. (37) has no x_fRF);\n"
                "  with (48) and (39) the forward camera, the vehicle's origin, is 152.4 mm ahead, at %s.\n",
                v(result.case_iii_vehicle_planar).c_str());
  out << line;
  out << "Rotation errors are angles from the measured identity; the paper's printed matrices are not rotations.\n";
  return out.str();
}

}  // namespace daisy::paper
