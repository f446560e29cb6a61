#include "fusion/uav_core.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

#include "geometry/plane_pose.hpp"
#include "geometry/uav_regulation.hpp"
#include "runtime/ids.hpp"
#include "scenario/truth.hpp"

namespace daisy::services::fusion {
namespace {

using geometry::Points2;
using geometry::Pose;

std::uint64_t tagKey(const scenario::Target& t) {
  return runtime::targetKey(runtime::kAprilTagFamily, static_cast<std::uint32_t>(t.code));
}

Points2 cornersOf(const msg::TargetObservation& obs) {
  Points2 out(4);
  for (int i = 0; i < 4; ++i) out[static_cast<std::size_t>(i)] = {obs.corners_px[2 * i], obs.corners_px[2 * i + 1]};
  return out;
}

/// The corners in the target frame (x, y on the plane), DESIGN.md's order.
Points2 planeCorners(double w, double h) { return {{-w / 2, h / 2}, {w / 2, h / 2}, {w / 2, -h / 2}, {-w / 2, -h / 2}}; }

const msg::TargetObservation* findTarget(const msg::FrameFeatures& f, std::uint64_t id) {
  for (const auto& t : f.targets)
    if (t.target_id == id) return &t;
  return nullptr;
}

double meanSigma(const msg::TargetObservation& obs) {
  double s = 0;
  for (int i = 0; i < 4; ++i) s += obs.corner_covariance_px2[4 * i] + obs.corner_covariance_px2[4 * i + 3];
  return std::sqrt(std::max(s / 8.0, 1e-6));
}

msg::Pose toMsg(const Pose& T) {
  msg::Pose out;
  Eigen::Quaterniond q(T.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  out.position_m = {T.translation().x(), T.translation().y(), T.translation().z()};
  out.quaternion_wxyz = {q.w(), q.x(), q.y(), q.z()};
  return out;
}

template <class M>
void rowMajor(const M& m, double* out) {
  for (int r = 0; r < m.rows(); ++r)
    for (int c = 0; c < m.cols(); ++c) out[r * m.cols() + c] = m(r, c);
}

Eigen::Matrix<double, 6, 1> errorVector(const geometry::uav::RegulationError& e) {
  Eigen::Matrix<double, 6, 1> v;
  v << e.e_v, e.e_w;
  return v;
}

}  // namespace

bool isMothership(const scenario::Scenario& scenario, const std::string& vehicle) {
  const scenario::Vehicle* self = nullptr;
  for (const auto& v : scenario.vehicles)
    if (v.id == vehicle) self = &v;
  if (self == nullptr || self->kind != scenario::VehicleKind::kAir || self->cameras.empty()) return false;
  for (const auto& t : scenario.targets)
    if (t.mounted() && t.mounted_on != vehicle) return true;
  return false;
}

UavSiteResult uavSiteFrom(const scenario::Scenario& scenario, const std::string& vehicle, const UavGoal& goal) {
  UavSiteResult out;
  auto fail = [&](const std::string& problem) {
    out.error = problem;
    return out;
  };
  UavSite site;
  site.mothership = vehicle;
  site.mothership_id = runtime::stableId(vehicle);
  const scenario::Vehicle* self = nullptr;
  for (const auto& v : scenario.vehicles)
    if (v.id == vehicle) self = &v;
  if (self == nullptr) return fail("no vehicle \"" + vehicle + "\" in the scenario");
  if (self->cameras.empty()) return fail("vehicle " + vehicle + " has no camera");
  site.camera_name = self->cameras.front().id;
  site.camera_id = runtime::stableId(site.camera_name);
  site.camera = self->cameras.front().intrinsics;
  site.T_V_C = self->cameras.front().T_V_C;
  const auto& A = site.camera;
  const auto& B = goal.camera;
  if (std::abs(A.fx - B.fx) > 1e-6 * A.fx || std::abs(A.fy - B.fy) > 1e-6 * A.fy || std::abs(A.cx - B.cx) > 1e-6 * A.fx ||
      std::abs(A.cy - B.cy) > 1e-6 * A.fy)
    return fail("the goal image was taken with other intrinsics than camera " + site.camera_name +
                "'s (the UAV paper's relations take one A for I and I_R)");

  const scenario::Target* reference = nullptr;
  for (const auto& t : scenario.targets)
    if (t.surveyed && !t.mounted() && t.family == scenario::TargetFamily::kAprilTag36h11 && goal.find(tagKey(t))) {
      reference = &t;
      break;
    }
  if (reference == nullptr) return fail("no surveyed AprilTag of the scenario is in the goal image (the reference object)");
  site.reference_name = reference->id;
  site.reference_id = tagKey(*reference);
  site.T_G_Fstar = reference->T_G_T;
  site.target_width_m = reference->width_m;
  site.target_height_m = reference->height_m;

  for (const auto& t : scenario.targets) {
    if (!t.mounted() || t.mounted_on == vehicle) continue;
    if (t.family != scenario::TargetFamily::kAprilTag36h11)
      return fail("target " + t.id + " on " + t.mounted_on + ": a drone carries an AprilTag");
    if (std::abs(t.width_m - site.target_width_m) > 1e-9 || std::abs(t.height_m - site.target_height_m) > 1e-9)
      return fail("target " + t.id + " on " + t.mounted_on + " differs in size from the reference object " +
                  reference->id + " (the UAV paper takes the same shape for both)");
    if (!goal.find(tagKey(t)))
      return fail("target " + t.id + " of drone " + t.mounted_on + " is not in the goal image: no desired pose");
    site.drones.push_back({t.mounted_on, runtime::stableId(t.mounted_on), tagKey(t), t.T_V_T});
  }
  if (site.drones.empty()) return fail("no drone: no other vehicle carries a target");
  out.site = std::move(site);
  return out;
}

UavCore::UavCore(UavSite site, UavGoal goal, UavOptions options)
    : site_(std::move(site)), goal_(std::move(goal)), options_(options),
      source_id_(runtime::stableId("fusion/" + site_.mothership)) {
  const msg::TargetObservation* ref = goal_.find(site_.reference_id);
  if (ref == nullptr) throw std::invalid_argument("the goal image has no reference object");
  const geometry::PlanePoseResult pose = geometry::estimatePlanePose(
      planeCorners(site_.target_width_m, site_.target_height_m), cornersOf(*ref), goal_.camera.K(), meanSigma(*ref));
  if (!pose.ok()) throw std::invalid_argument("the reference object's pose in the goal image: not found");
  T_IR_Fstar_ = pose.T_C_T;
  if (goal_.reference_rotation) T_IR_Fstar_.linear() = goal_.reference_rotation->toRotationMatrix();
  z_star_r1_ = (T_IR_Fstar_ * Eigen::Vector3d(-site_.target_width_m / 2, site_.target_height_m / 2, 0)).z();
}

UavOutcome UavCore::onFeatures(const msg::FrameFeatures& features) const {
  UavOutcome out;
  if (features.camera_id != site_.camera_id) return out;
  const Eigen::Matrix3d A = site_.camera.K();
  // The relations take the paper's target frames, z into the target (DESIGN.md, "Where daisy reads the
  // papers differently"): a face-up target seen from above is then near the identity, far from the half
  // turn where e_w's quaternion changes sign. Rotations go out in daisy's frames again.
  const Eigen::Matrix3d flip = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d R_star_r = T_IR_Fstar_.linear() * flip;
  const msg::TargetObservation* ref = findTarget(features, site_.reference_id);
  const msg::TargetObservation* ref_goal = goal_.find(site_.reference_id);
  const Points2 plane = planeCorners(site_.target_width_m, site_.target_height_m);

  // The camera in G from the reference object; every drone's pose hangs on it.
  std::optional<geometry::PlanePoseResult> camera_from_ref;
  Pose T_G_C = Pose::Identity();
  if (ref != nullptr) {
    camera_from_ref = geometry::estimatePlanePose(plane, cornersOf(*ref), A, meanSigma(*ref));
    if (camera_from_ref->ok()) {
      T_G_C = site_.T_G_Fstar * camera_from_ref->T_C_T.inverse();
      msg::VehiclePose mothership;
      mothership.vehicle_id = site_.mothership_id;
      mothership.source_id = source_id_;
      mothership.stamp_ns = features.stamp_ns;
      mothership.T_G_V = toMsg(T_G_C * site_.T_V_C.inverse());
      Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Zero();
      const Eigen::Matrix3d R = T_G_C.linear();
      cov.topLeftCorner<3, 3>() = R * camera_from_ref->covariance.topLeftCorner<3, 3>() * R.transpose();
      cov.bottomRightCorner<3, 3>() = R * camera_from_ref->covariance.bottomRightCorner<3, 3>() * R.transpose();
      rowMajor(cov, mothership.covariance.data());
      mothership.sources.push_back({site_.reference_id, site_.camera_id, 0});
      out.poses.push_back(std::move(mothership));
    }
  }

  for (const UavDrone& drone : site_.drones) {
    msg::UavError error;
    error.uav_id = drone.uav_id;
    error.source_id = source_id_;
    error.stamp_ns = features.stamp_ns;
    error.reference_depth_m = z_star_r1_;
    const msg::TargetObservation* seen = findTarget(features, drone.target_id);
    const msg::TargetObservation* desired = goal_.find(drone.target_id);
    if (ref == nullptr || seen == nullptr) {
      error.status = msg::UavStatus::kLost;
      error.detail = ref == nullptr ? "the reference object is not in the image" : "the drone's target is not in the image";
      out.errors.push_back(std::move(error));
      continue;
    }
    geometry::uav::UavImagePoints points{cornersOf(*seen), cornersOf(*ref), cornersOf(*desired), cornersOf(*ref_goal)};
    const geometry::uav::RegulationError e = geometry::uav::regulationErrorFromImages(points, A, R_star_r, options_.level);
    const auto finite = [](const auto& m) { return m.allFinite(); };
    if (!e.ok() || !finite(e.e_v) || !finite(e.e_w) || !(e.depth_ratio_1 > 0) || !(e.alpha_1 > 0)) {
      error.status = msg::UavStatus::kAmbiguous;
      error.detail = e.ok() ? "depth ratios not positive" : e.detail;
      out.errors.push_back(std::move(error));
      continue;
    }
    error.status = msg::UavStatus::kTracked;
    for (int i = 0; i < 3; ++i) {
      error.e_v[static_cast<std::size_t>(i)] = e.e_v[i];
      error.e_omega[static_cast<std::size_t>(i)] = e.e_w[i];
      error.m_e[static_cast<std::size_t>(i)] = e.m_e[i];
    }
    rowMajor(Eigen::Matrix3d(e.R_prime * flip), error.R_prime.data());
    rowMajor(Eigen::Matrix3d(e.R_rd * flip), error.R_rd.data());
    error.depth_ratios = {e.alpha_1, e.alpha_r1, e.alpha_rd1, e.depth_ratio_1};

    if (options_.covariance) {
      // First order: J C Jᵀ over the 32 corner coordinates (current drone, current reference, goal drone,
      // goal reference), J by forward differences of the whole chain.
      const std::array<const msg::TargetObservation*, 4> sources{seen, ref, desired, ref_goal};
      const Eigen::Matrix<double, 6, 1> e0 = errorVector(e);
      Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Zero();
      constexpr double kStep_px = 1e-3;
      std::array<Points2*, 4> sets{&points.uav_px, &points.reference_px, &points.desired_px, &points.reference_apriori_px};
      bool ok = true;
      for (std::size_t s = 0; s < 4 && ok; ++s) {
        for (std::size_t c = 0; c < 4 && ok; ++c) {
          Eigen::Matrix<double, 6, 2> J;
          for (int axis = 0; axis < 2; ++axis) {
            (*sets[s])[c][axis] += kStep_px;
            const auto ep = geometry::uav::regulationErrorFromImages(points, A, R_star_r, options_.level);
            (*sets[s])[c][axis] -= kStep_px;
            if (!ep.ok()) {
              ok = false;
              break;
            }
            J.col(axis) = (errorVector(ep) - e0) / kStep_px;
          }
          if (!ok) break;
          const double* C = &sources[s]->corner_covariance_px2[4 * c];
          Eigen::Matrix2d Cc;
          Cc << C[0], C[1], C[2], C[3];
          cov += J * Cc * J.transpose();
        }
      }
      if (!ok || !cov.allFinite()) {
        error.status = msg::UavStatus::kAmbiguous;
        error.detail = "the errors' uncertainty could not be propagated (degenerate corners)";
        out.errors.push_back(std::move(error));
        continue;
      }
      cov = 0.5 * (cov + cov.transpose()).eval();
      rowMajor(cov, error.covariance.data());
      const double sigma_max = std::sqrt(cov.diagonal().maxCoeff());
      if (sigma_max > options_.max_sigma) {
        error.status = msg::UavStatus::kAmbiguous;
        error.detail = "uncertainty " + std::to_string(sigma_max) + " above " + std::to_string(options_.max_sigma);
      }
    }

    if (error.status == msg::UavStatus::kTracked && camera_from_ref && camera_from_ref->ok()) {
      const geometry::PlanePoseResult drone_pose = geometry::estimatePlanePose(plane, cornersOf(*seen), A, meanSigma(*seen));
      if (drone_pose.ok()) {
        msg::VehiclePose pose;
        pose.vehicle_id = drone.uav_id;
        pose.source_id = source_id_;
        pose.stamp_ns = features.stamp_ns;
        pose.T_G_V = toMsg(T_G_C * drone_pose.T_C_T * drone.T_V_F.inverse());
        // Both plane poses' covariances, turned into G (the lever arm between them is left out).
        const Eigen::Matrix3d R = T_G_C.linear();
        Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Zero();
        const Eigen::Matrix<double, 6, 6> sum = drone_pose.covariance + camera_from_ref->covariance;
        cov.topLeftCorner<3, 3>() = R * sum.topLeftCorner<3, 3>() * R.transpose();
        cov.bottomRightCorner<3, 3>() = R * sum.bottomRightCorner<3, 3>() * R.transpose();
        rowMajor(cov, pose.covariance.data());
        pose.sources.push_back({drone.target_id, site_.camera_id, 0});
        out.poses.push_back(std::move(pose));
      }
    }
    out.errors.push_back(std::move(error));
  }
  return out;
}

}  // namespace daisy::services::fusion
