#include "localization/target_homography.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "geometry/greenhouse_cases.hpp"
#include "geometry/homography_decomposition.hpp"

namespace daisy::localization {
namespace {

constexpr double kPi = 3.14159265358979323846;

TargetHomography failed(TargetHomography e, HomographyChoice choice, std::string detail) {
  e.choice = choice;
  e.detail = std::move(detail);
  return e;
}

}  // namespace

const char* toString(HomographyChoice choice) {
  switch (choice) {
    case HomographyChoice::kChosen:
      return "chosen";
    case HomographyChoice::kNotCalibrated:
      return "not_calibrated";
    case HomographyChoice::kDegenerateCorners:
      return "degenerate_corners";
    case HomographyChoice::kDegenerateReference:
      return "degenerate_reference";
    case HomographyChoice::kInvalidDecomposition:
      return "invalid_decomposition";
    case HomographyChoice::kNoPositiveDepth:
      return "no_positive_depth";
    case HomographyChoice::kPureRotationBehind:
      return "pure_rotation_behind";
  }
  return "unknown";
}

Pose TargetHomography::cameraMotion(std::size_t index) const {
  const DecompositionCandidate& c = candidates.at(index);
  return referenceMotion(c.R, c.x_h, reference_distance_m);
}

TargetHomography estimateTargetHomography(const TargetView& view, const RigCamera& camera,
                                          const std::array<Eigen::Vector3d, 4>& corners_T,
                                          const std::optional<Pose>& T_G_T, double reference_distance_m,
                                          bool ground_vehicle) {
  return estimateTargetHomography(view, camera, corners_T, T_G_T,
                                  canonicalReferenceView(corners_T, camera.K, reference_distance_m),
                                  ground_vehicle);
}

TargetHomography estimateTargetHomography(const TargetView& view, const RigCamera& camera,
                                          const std::array<Eigen::Vector3d, 4>& corners_T,
                                          const std::optional<Pose>& T_G_T, const ReferenceView& reference,
                                          bool ground_vehicle) {
  TargetHomography e;
  e.target_id = view.target_id;
  e.reference_distance_m = reference.distance_m;
  const double d_ref = reference.distance_m;

  const geometry::Points2 p_cur(view.corners_px.begin(), view.corners_px.end());
  geometry::Points2 s_plane;
  for (const auto& s : corners_T) s_plane.push_back(s.head<2>());
  const geometry::HomographyResult plane = geometry::estimateHomography(s_plane, p_cur);
  if (!plane.ok())
    return failed(e, HomographyChoice::kDegenerateCorners,
                  std::string("degenerate corners: ") + geometry::toString(plane.status));
  e.G_plane = plane.G;
  if (!T_G_T) return failed(e, HomographyChoice::kNotCalibrated, "target not calibrated");

  // Cases II / III: G_cur_ref from the reference and current pixels, H = A⁻¹ G A, its decomposition with
  // π*'s normal in Cref as the prior (nᵀ m̄* = d*), eqs. (25)-(27).
  geometry::DecompositionOptions options;
  options.normal_prior = Eigen::Vector3d::UnitZ();
  const geometry::greenhouse::CameraMotion motion = geometry::greenhouse::cameraMotionFromReference(
      reference.p_ref_px, p_cur, reference.K, camera.K, d_ref, options);
  if (!motion.homography.ok())
    return failed(
        e, HomographyChoice::kDegenerateReference,
        std::string("degenerate reference homography: ") + geometry::toString(motion.homography.status));
  e.G = motion.homography.G;
  const geometry::HomographyDecomposition& decomposition = motion.decomposition;
  if (decomposition.status == geometry::DecompositionStatus::kInvalidHomography)
    return failed(e, HomographyChoice::kInvalidDecomposition,
                  std::string("decomposition: ") + geometry::toString(decomposition.status));
  e.H = decomposition.H;
  // The target's centre has reference normalized coordinates (0, 0) in the canonical view: eq. (25).
  const double alpha = 1.0 / decomposition.H(2, 2);
  e.alpha = std::isfinite(alpha) ? alpha : 0.0;

  const std::size_t count = std::min<std::size_t>(decomposition.solutions.size(), 8);
  std::vector<double> planar_cost(count, 0.0);
  for (std::size_t k = 0; k < count; ++k) {
    const auto& s = decomposition.solutions[k];
    DecompositionCandidate c;
    c.R = s.R;
    c.x_h = s.t;
    c.n = s.n;
    double sum2 = 0;
    bool in_front = true;
    for (std::size_t i = 0; i < 4; ++i) {
      const Eigen::Vector3d q = s.R * reference.m_ref[i] + d_ref * s.t;
      if (!(q.z() > 1e-12)) {
        in_front = false;
        break;
      }
      sum2 += ((camera.K * q).hnormalized() - p_cur[i]).squaredNorm();
    }
    c.reprojection_error_px = in_front ? std::sqrt(sum2 / 4.0) : kBehindCameraErrorPx;
    if (!std::isfinite(c.reprojection_error_px)) c.reprojection_error_px = kBehindCameraErrorPx;
    // A pure rotation's single solution has no normal; its visibility is that of the corners.
    c.visible =
        decomposition.status == geometry::DecompositionStatus::kPureRotation ? in_front : s.positive_depth;
    e.candidates.push_back(c);
    if (ground_vehicle && c.visible) {
      // Planar constraint: V's z axis along G's, V's origin on the floor (greenhouse paper, section 3).
      const Pose T_G_V =
          vehicleFromReferenceMotion(*T_G_T, reference.T_T_Cref, e.cameraMotion(k), camera.T_V_C);
      const double tilt = std::atan2(T_G_V.linear().col(2).head<2>().norm(), T_G_V.linear()(2, 2));
      planar_cost[k] = tilt + std::abs(T_G_V.translation().z()) / d_ref;
    }
  }

  switch (decomposition.status) {
    case geometry::DecompositionStatus::kPureRotation:
      if (!e.candidates.front().visible)
        return failed(e, HomographyChoice::kPureRotationBehind,
                      "pure rotation with corners behind the camera");
      e.chosen_index = 0;
      e.margin = kPi;
      e.choice = HomographyChoice::kChosen;
      e.detail = "pure rotation: the camera is at the reference view's centre";
      return e;
    case geometry::DecompositionStatus::kNoPositiveDepth:
      return failed(e, HomographyChoice::kNoPositiveDepth,
                    std::string("decomposition: ") + geometry::toString(decomposition.status));
    default:
      break;
  }
  const int by_normal = decomposition.chosen;
  e.choice = HomographyChoice::kChosen;
  if (!ground_vehicle) {
    e.chosen_index = by_normal;
    e.margin = std::isfinite(decomposition.margin_rad) ? decomposition.margin_rad : kPi;
    e.detail = "normal prior";
    return e;
  }
  // Ground vehicle: normal error plus the planar constraint's violation (tilt, rad; height / d*).
  double best = std::numeric_limits<double>::infinity(), runner_up = best;
  int chosen = -1;
  for (std::size_t k = 0; k < count; ++k) {
    if (!e.candidates[k].visible) continue;
    const double cost = decomposition.solutions[k].normal_error_rad + planar_cost[k];
    if (cost < best) {
      runner_up = best;
      best = cost;
      chosen = static_cast<int>(k);
    } else if (cost < runner_up) {
      runner_up = cost;
    }
  }
  e.chosen_index = chosen;
  e.margin = std::isfinite(runner_up) ? runner_up - best : kPi;
  if (chosen == by_normal) {
    e.detail = "normal prior (planar constraint agrees)";
  } else {
    const auto c = static_cast<std::size_t>(chosen), n = static_cast<std::size_t>(by_normal);
    char buffer[256];
    std::snprintf(
        buffer, sizeof buffer,
        "planar constraint decided: candidate %d (normal error %.4f rad, planar %.4f) over the normal "
        "prior's %d (normal error %.4f rad, planar %.4f)",
        chosen, decomposition.solutions[c].normal_error_rad, planar_cost[c], by_normal,
        decomposition.solutions[n].normal_error_rad, planar_cost[n]);
    e.detail = buffer;
  }
  return e;
}

}  // namespace daisy::localization
