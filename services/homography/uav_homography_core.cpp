#include "homography/uav_homography_core.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "geometry/plane_pose.hpp"
#include "geometry/target_corners.hpp"

namespace daisy::services::homography {
namespace {

using geometry::HomographyDecomposition;
using geometry::HomographySolution;
using geometry::Points2;

constexpr double kPi = 3.14159265358979323846;

using localization::TargetView;
using localization::UavDecompositionCandidate;
using localization::UavHomographySample;
using localization::UavPlaneHomography;
using localization::UavTrack;

const TargetView* findTarget(const localization::FrameObservations& f, std::uint64_t id) {
  for (const auto& t : f.targets)
    if (t.target_id == id) return &t;
  return nullptr;
}

/// RMS distance (px) between p_b and A (R + t nᵀ) A⁻¹ p_a over the points; +inf behind the camera.
double reprojectionErrorPx(const HomographySolution& s, const Eigen::Matrix3d& A, const Points2& p_a, const Points2& p_b) {
  const Eigen::Matrix3d G = A * (s.R + s.t * s.n.transpose()) * A.inverse();
  double sum2 = 0;
  for (std::size_t i = 0; i < p_a.size(); ++i) {
    const Eigen::Vector3d q = G * p_a[i].homogeneous();
    if (!(std::abs(q.z()) > 1e-12)) return std::numeric_limits<double>::infinity();
    sum2 += (q.hnormalized() - p_b[i]).squaredNorm();
  }
  return std::sqrt(sum2 / static_cast<double>(p_a.size()));
}

UavDecompositionCandidate candidateOf(const HomographySolution& s, const Eigen::Matrix3d& A, const Points2& p_a,
                                      const Points2& p_b) {
  UavDecompositionCandidate c;
  c.R = s.R;
  c.x_h = s.t;
  c.n = s.n;
  c.reprojection_error_px = reprojectionErrorPx(s, A, p_a, p_b);
  if (!std::isfinite(c.reprojection_error_px)) c.reprojection_error_px = 1e6;
  c.visible = s.positive_depth;
  return c;
}

/// One homography of the sample: G, the known-normal decomposition `known` (from p_a to p_b), and every
/// candidate of the free decomposition, the one whose normal is nearest the known normal chosen.
UavPlaneHomography planeOf(const Eigen::Matrix3d& G, const HomographyDecomposition& known, const Eigen::Matrix3d& A,
                           const Points2& p_a, const Points2& p_b) {
  UavPlaneHomography out;
  out.G = G;
  out.H = known.H;
  for (std::size_t i = 0; i < 4 && i < known.depth_ratios.size(); ++i) out.alpha[i] = known.depth_ratios[i];
  const HomographySolution& solution = known.best();
  out.known_normal = candidateOf(solution, A, p_a, p_b);
  geometry::DecompositionOptions options;
  options.normal_prior = solution.n;
  const HomographyDecomposition free = geometry::decomposeHomography(
      A.inverse() * G * A, geometry::normalizedPoints(p_a, A), geometry::normalizedPoints(p_b, A), options);
  for (std::size_t k = 0; k < free.solutions.size() && k < 8; ++k)
    out.candidates.push_back(candidateOf(free.solutions[k], A, p_a, p_b));
  out.chosen_index = free.ok() ? free.chosen : -1;
  out.margin_rad = std::isfinite(free.margin_rad) ? free.margin_rad : kPi;
  return out;
}

}  // namespace

UavHomographyCore::UavHomographyCore(UavSite site, UavGoal goal) : site_(std::move(site)), goal_(std::move(goal)) {
  const TargetView* ref = goal_.find(site_.reference_id);
  if (ref == nullptr) throw std::invalid_argument("the goal image has no reference object");
  const geometry::PlanePoseResult pose =
      geometry::estimatePlanePose(geometry::planeCorners(site_.target_width_m, site_.target_height_m),
                                  localization::pixelsOf(*ref), goal_.camera.K(), localization::meanCornerSigma(*ref));
  if (!pose.ok()) throw std::invalid_argument("the reference object's pose in the goal image: not found");
  T_IR_Fstar_ = pose.T_C_T;
  if (goal_.reference_rotation) T_IR_Fstar_.linear() = goal_.reference_rotation->toRotationMatrix();
  R_star_r_ = T_IR_Fstar_.linear() * localization::paperFrameFlip();
  z_star_r1_ = (T_IR_Fstar_ * Eigen::Vector3d(-site_.target_width_m / 2, site_.target_height_m / 2, 0)).z();
}

std::vector<UavHomographySample> UavHomographyCore::onFeatures(const localization::FrameObservations& features) const {
  std::vector<UavHomographySample> out;
  if (features.camera_id != site_.camera_id) return out;
  const Eigen::Matrix3d A = site_.camera.K();
  const TargetView* ref = findTarget(features, site_.reference_id);
  const TargetView* ref_goal = goal_.find(site_.reference_id);
  for (const UavDrone& drone : site_.drones) {
    UavHomographySample h;
    h.uav_id = drone.uav_id;
    h.camera_id = site_.camera_id;
    h.vehicle_id = site_.mothership_id;
    h.stamp_ns = features.stamp_ns;
    h.sequence_number = features.sequence_number;
    h.R_star_r = R_star_r_;
    h.reference_depth_m = z_star_r1_;
    h.reference_apriori = *ref_goal;
    h.desired = *goal_.find(drone.target_id);  // uavSiteFrom checked that the goal has every drone
    if (ref != nullptr) h.reference = *ref;
    const TargetView* seen = findTarget(features, drone.target_id);
    if (seen != nullptr) h.drone = *seen;
    if (ref == nullptr || seen == nullptr) {
      h.status = UavTrack::kLost;
      h.detail = ref == nullptr ? "the reference object is not in the image" : "the drone's target is not in the image";
      out.push_back(std::move(h));
      continue;
    }
    const geometry::uav::UavImagePoints points = localization::imagePointsOf(h);
    const geometry::uav::UavHomographies homographies = geometry::uav::uavHomographies(points, A, R_star_r_);
    if (!homographies.ok()) {
      h.status = UavTrack::kAmbiguous;
      h.detail = homographies.detail;
      out.push_back(std::move(h));
      continue;
    }
    h.status = UavTrack::kTracked;
    h.G = planeOf(homographies.G, homographies.H, A, points.reference_px, points.uav_px);
    h.G_rd = planeOf(homographies.G_rd, homographies.H_rd, A, points.reference_apriori_px, points.desired_px);
    h.G_r = planeOf(homographies.G_r, homographies.H_r, A, points.reference_px, points.reference_apriori_px);
    out.push_back(std::move(h));
  }
  return out;
}

}  // namespace daisy::services::homography
