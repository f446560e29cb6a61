#include "fusion/fusion_core.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "geometry/covariance.hpp"
#include "geometry/homography.hpp"
#include "geometry/homography_decomposition.hpp"
#include "geometry/plane_pose.hpp"
#include "geometry/pose_estimation.hpp"
#include "geometry/rotation.hpp"
#include "runtime/ids.hpp"

namespace daisy::services::fusion {

using geometry::PoseModel;
using geometry::PoseObservation;
using mapping::Vector6;

/// One target seen by one camera at the instant being estimated.
struct FusionCore::Seen {
  const Camera* camera = nullptr;
  std::uint64_t target_id = 0;
  const mapping::MapEntry* entry = nullptr;
  std::array<Eigen::Vector2d, 4> corners_px{};
  std::array<Eigen::Matrix2d, 4> covariances_px2{};
  const msg::HomographyEstimate* homography = nullptr;
  std::optional<mapping::Localizer> localizer;
};

namespace {

const Eigen::Vector3d kReferenceNormal(0, 0, 1);  // π*'s normal in Cref: nᵀ m̄* = d* > 0

Pose makePose(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Pose T = Pose::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

Eigen::Matrix3d rowMajor3(const std::array<double, 9>& a) {
  Eigen::Matrix3d M;
  M << a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8];
  return M;
}

/// d(pixel)/d(p_C) of an ideal pinhole camera.
Eigen::Matrix<double, 2, 3> projectionJacobian(const Eigen::Matrix3d& K, const Eigen::Vector3d& p_C) {
  const double iz = 1.0 / p_C.z();
  const double x = p_C.x() * iz, y = p_C.y() * iz;
  Eigen::Matrix<double, 2, 3> J;
  J << K(0, 0) * iz, K(0, 1) * iz, -(K(0, 0) * x + K(0, 1) * y) * iz, 0, K(1, 1) * iz, -K(1, 1) * y * iz;
  return J;
}

/// Pixel covariance that a target's pose covariance (left perturbation in G) adds to its corner s.
Eigen::Matrix2d targetPixelCovariance(const Matrix6& covariance_T, const Pose& T_G_T, const Eigen::Vector3d& s,
                                      const Pose& T_C_G, const Eigen::Matrix3d& K) {
  if (covariance_T.isZero(0)) return Eigen::Matrix2d::Zero();
  const Eigen::Vector3d Rs = T_G_T.linear() * s;
  Eigen::Matrix<double, 3, 6> dp_G;
  dp_G.leftCols<3>() = Eigen::Matrix3d::Identity();
  dp_G.rightCols<3>() = -geometry::skew(Rs);
  const Eigen::Vector3d p_C = T_C_G * (T_G_T * s);
  if (!(p_C.z() > 0)) return Eigen::Matrix2d::Zero();
  const Eigen::Matrix<double, 2, 6> J = projectionJacobian(K, p_C) * T_C_G.linear() * dp_G;
  return J * covariance_T * J.transpose();
}

/// Jacobian of T_G_X = T_G_A * T_A_X with respect to a left perturbation of T_G_A (both in G):
/// δt_X = δt_A - [t_X - t_A]x δθ_A, δθ_X = δθ_A.
Matrix6 composeJacobian(const Pose& T_G_A, const Pose& T_G_X) {
  Matrix6 J = Matrix6::Identity();
  J.topRightCorner<3, 3>() = -geometry::skew(T_G_X.translation() - T_G_A.translation());
  return J;
}

Matrix6 symmetric(const Matrix6& M) { return 0.5 * (M + M.transpose()); }

/// Zeroes the rows and columns a planar (x, y, yaw) estimate holds fixed.
Matrix6 planarCovariance(const Matrix6& M) {
  Matrix6 out = Matrix6::Zero();
  const std::array<int, 3> free = {0, 1, 5};
  for (int i : free)
    for (int j : free) out(i, j) = M(i, j);
  return out;
}

std::vector<Eigen::Vector2d> planeCorners(const mapping::TargetInfo& info) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& s : mapping::targetCorners(info)) out.push_back(s.head<2>());
  return out;
}

/// Index of the candidate to use: the homography service's chosen one; when it chose none, the visible one
/// whose normal is closest to π*'s known normal in Cref.
int seedCandidate(const msg::HomographyEstimate& h) {
  if (h.chosen_index >= 0 && static_cast<std::size_t>(h.chosen_index) < h.candidates.size()) return h.chosen_index;
  int best = -1;
  double best_dot = -2;
  for (std::size_t i = 0; i < h.candidates.size(); ++i) {
    const auto& c = h.candidates[i];
    if (!c.visible) continue;
    const Eigen::Vector3d n(c.n[0], c.n[1], c.n[2]);
    const double dot = n.normalized().dot(kReferenceNormal);
    if (dot > best_dot) {
      best_dot = dot;
      best = static_cast<int>(i);
    }
  }
  return best;
}

/// Reference pixels p*_i = K project(T_Cref_T s_i).
geometry::Points2 referencePixels(const std::vector<Eigen::Vector3d>& corners_T, const Eigen::Matrix3d& K, double d) {
  const Pose T_Cref_T = referenceCameraInTarget(d).inverse();
  geometry::Points2 out;
  for (const auto& s : corners_T) out.push_back((K * (T_Cref_T * s)).hnormalized());
  return out;
}

/// The seed relation for one view, recomputed from pixels (for the covariance): T_G_V, or nullopt.
/// The solution followed is the positive-depth one whose R is closest to `R_chosen`.
std::optional<Pose> seedFromPixels(const geometry::Points2& p_ref, const geometry::Points2& p_cur,
                                   const Eigen::Matrix3d& K, double d, const Pose& T_G_T, const Pose& T_V_C,
                                   const Eigen::Matrix3d& R_chosen) {
  const auto G = geometry::estimateHomography(p_ref, p_cur);
  if (!G.ok()) return std::nullopt;
  geometry::DecompositionOptions options;
  options.normal_prior = kReferenceNormal;
  const auto decomposition = geometry::decomposeHomography(geometry::euclideanHomography(G.G, K, K),
                                                           geometry::normalizedPoints(p_ref, K),
                                                           geometry::normalizedPoints(p_cur, K), options);
  if (decomposition.solutions.empty()) return std::nullopt;
  const geometry::HomographySolution* s = nullptr;
  double best = std::numeric_limits<double>::infinity();
  for (const auto& solution : decomposition.solutions) {
    if (!solution.positive_depth) continue;
    const double distance = geometry::rotationAngle(solution.R * R_chosen.transpose());
    if (distance < best) {
      best = distance;
      s = &solution;
    }
  }
  if (!s) return std::nullopt;
  const Pose T_Ccur_Cref = makePose(s->R, d * s->t);
  return T_G_T * referenceCameraInTarget(d) * T_Ccur_Cref.inverse() * T_V_C.inverse();
}

bool finiteCorners(const msg::TargetObservation& o) {
  for (double v : o.corners_px)
    if (!std::isfinite(v)) return false;
  for (double v : o.corner_covariance_px2)
    if (!std::isfinite(v)) return false;
  return true;
}

}  // namespace

const char* toString(Estimator estimator) { return estimator == Estimator::kRig ? "rig" : "seed"; }

Pose referenceCameraInTarget(double reference_distance_m) {
  return makePose(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix(),
                  Eigen::Vector3d(0, 0, reference_distance_m));
}

std::vector<SiteTarget> siteTargets(const scenario::Scenario& site) {
  std::vector<SiteTarget> out;
  for (const auto& t : site.targets) {
    SiteTarget target;
    const bool tag = t.family == scenario::TargetFamily::kAprilTag36h11;
    target.info.family = std::string(tag ? runtime::kAprilTagFamily : runtime::kColourFamily);
    target.info.code = tag ? static_cast<std::uint32_t>(t.code) : static_cast<std::uint32_t>(t.colour);
    target.info.target_id = runtime::targetKey(target.info.family, target.info.code);
    target.info.name = t.id;
    target.info.width_m = t.width_m;
    target.info.height_m = t.height_m;
    if (t.surveyed) target.surveyed_T_G_T = t.T_G_T;  // the only pose fusion may read
    out.push_back(target);
  }
  return out;
}

FusionOptions fusionOptionsFor(const scenario::Scenario& site, const std::string& vehicle_name, Estimator primary) {
  const auto it = std::find_if(site.vehicles.begin(), site.vehicles.end(),
                               [&](const scenario::Vehicle& v) { return v.id == vehicle_name; });
  if (it == site.vehicles.end()) {
    throw std::invalid_argument("--vehicle: no vehicle \"" + vehicle_name + "\" in scenario " + site.name);
  }
  FusionOptions options;
  options.vehicle_name = vehicle_name;
  options.vehicle_id = runtime::stableId(vehicle_name);
  options.air_vehicle = it->kind == scenario::VehicleKind::kAir;
  options.primary = primary;
  options.source_id = runtime::stableId("fusion/" + vehicle_name);
  options.rig_source_id = runtime::stableId("fusion/" + vehicle_name + "/rig");
  options.seed_source_id = runtime::stableId("fusion/" + vehicle_name + "/seed");
  return options;
}

FusionCore::FusionCore(FusionOptions options, const std::vector<SiteTarget>& site, mapping::TargetMap map)
    : options_(std::move(options)), map_(options_.promotion) {
  for (const auto& target : site) {
    if (target.surveyed_T_G_T) {
      map_.addSurveyed(target.info, *target.surveyed_T_G_T);
    } else {
      map_.addTarget(target.info);
    }
  }
  map_.adoptEstimates(map);
}

InputResult FusionCore::onCameraInfo(const msg::CameraInfo& info) {
  if (info.vehicle_id != options_.vehicle_id) return InputResult::ignored("other_vehicle");
  const auto& q = info.T_V_C.quaternion_wxyz;
  const double q_norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  const bool finite = std::isfinite(info.fx_px) && std::isfinite(info.fy_px) && std::isfinite(info.cx_px) &&
                      std::isfinite(info.cy_px) && std::isfinite(info.skew_px) && std::isfinite(q_norm) &&
                      std::isfinite(info.T_V_C.position_m[0]) && std::isfinite(info.T_V_C.position_m[1]) &&
                      std::isfinite(info.T_V_C.position_m[2]);
  if (!finite || !(info.fx_px > 0) || !(info.fy_px > 0) || std::abs(q_norm - 1.0) > 1e-3) {
    return InputResult::dropped("invalid_camera_info");
  }
  Camera camera;
  camera.id = info.camera_id;
  camera.name = info.camera_name;
  camera.K << info.fx_px, info.skew_px, info.cx_px, 0, info.fy_px, info.cy_px, 0, 0, 1;
  camera.T_V_C = toPose(info.T_V_C);
  // Case II (forward camera) or III (reverse): the optical axis' heading in V, else the mounting's x.
  const double axis_x = camera.T_V_C.linear()(0, 2);
  camera.forward = std::abs(axis_x) > 1e-6 ? axis_x > 0 : camera.T_V_C.translation().x() >= 0;
  cameras_[camera.id] = camera;
  return InputResult::accepted();
}

InputResult FusionCore::checkStamp(std::int64_t stamp_ns, std::int64_t now_ns) {
  if (stamp_ns <= 0) return InputResult::dropped("zero_stamp");
  if (stamp_ns > now_ns + options_.max_future_ns) return InputResult::dropped("future_stamp");
  if (last_estimated_ns_ && stamp_ns <= *last_estimated_ns_ + options_.sync_tolerance_ns) {
    if (*last_estimated_ns_ - stamp_ns > options_.stream_restart_ns) {
      // A restarted simulator: the stream begins again (the map stays).
      last_estimated_ns_.reset();
      previous_pose_.reset();
      pending_.clear();
      return InputResult::accepted();
    }
    return InputResult::dropped("stale");
  }
  return InputResult::accepted();
}

FusionCore::Pending& FusionCore::pendingFor(std::int64_t stamp_ns, std::int64_t now_ns) {
  auto it = pending_.lower_bound(stamp_ns - options_.sync_tolerance_ns);
  if (it != pending_.end() && it->first <= stamp_ns + options_.sync_tolerance_ns) return it->second;
  Pending& p = pending_[stamp_ns];
  p.stamp_ns = stamp_ns;
  p.first_arrival_ns = now_ns;
  return p;
}

InputResult FusionCore::onFeatures(const msg::FrameFeatures& features, std::int64_t now_ns) {
  if (features.vehicle_id != options_.vehicle_id) return InputResult::ignored("other_vehicle");
  if (!cameras_.count(features.camera_id)) return InputResult::dropped("unknown_camera");
  for (const auto& t : features.targets)
    if (!finiteCorners(t)) return InputResult::dropped("non_finite");
  // Even a stale frame says the camera is back (its feature service restarted): the next instants
  // wait for it again instead of going on without it.
  last_features_ns_[features.camera_id] = now_ns;
  if (auto r = checkStamp(features.stamp_ns, now_ns); r.kind != InputResult::Kind::kAccepted) return r;
  Pending& p = pendingFor(features.stamp_ns, now_ns);
  if (!p.features.emplace(features.camera_id, features).second) return InputResult::dropped("duplicate");
  return InputResult::accepted();
}

InputResult FusionCore::onHomography(const msg::HomographyEstimate& estimate, std::int64_t now_ns) {
  if (estimate.vehicle_id != options_.vehicle_id) return InputResult::ignored("other_vehicle");
  if (!cameras_.count(estimate.camera_id)) return InputResult::dropped("unknown_camera");
  if (!map_.find(estimate.target_id)) return InputResult::dropped("unknown_target");
  last_homography_ns_ = now_ns;  // as for features: a stale estimate says the service is back
  if (auto r = checkStamp(estimate.stamp_ns, now_ns); r.kind != InputResult::Kind::kAccepted) return r;
  Pending& p = pendingFor(estimate.stamp_ns, now_ns);
  if (!p.homographies.emplace(std::make_pair(estimate.camera_id, estimate.target_id), estimate).second) {
    return InputResult::dropped("duplicate");
  }
  return InputResult::accepted();
}

InputResult FusionCore::onMapTarget(const msg::TargetEstimate& estimate) {
  if (estimate.source_id == options_.source_id) return InputResult::ignored("own_estimate");
  if (!map_.find(estimate.target_id)) return InputResult::ignored("target_not_in_site");
  mapping::ExternalEstimate external;
  external.source_id = estimate.source_id;
  switch (estimate.status) {
    case msg::TargetStatus::kSurveyed: external.status = mapping::TargetStatus::kSurveyed; break;
    case msg::TargetStatus::kChained: external.status = mapping::TargetStatus::kChained; break;
    case msg::TargetStatus::kCalibrated: external.status = mapping::TargetStatus::kCalibrated; break;
    default: external.status = mapping::TargetStatus::kUnknown; break;
  }
  external.T_G_T = toPose(estimate.T_G_T);
  for (int k = 0; k < 36; ++k) external.covariance(k / 6, k % 6) = estimate.covariance[static_cast<size_t>(k)];
  external.observation_count = static_cast<int>(estimate.observation_count);
  external.revision = estimate.revision;
  external.stamp_ns = estimate.stamp_ns;
  if (!map_.mergeExternal(estimate.target_id, external)) return InputResult::ignored("not_newer");
  return InputResult::accepted();
}

bool FusionCore::complete(const Pending& pending, std::int64_t now_ns) const {
  for (const auto& [id, camera] : cameras_) {
    (void)camera;
    if (pending.features.count(id)) continue;
    // A camera that delivered nothing for a while (its feature service is down) is not waited for.
    const auto last = last_features_ns_.find(id);
    if (last != last_features_ns_.end() && now_ns - last->second < options_.liveness_ns) return false;
  }
  const bool homographies_alive = last_homography_ns_ && now_ns - *last_homography_ns_ < options_.liveness_ns;
  if (!homographies_alive) return true;
  for (const auto& [camera_id, features] : pending.features) {
    for (const auto& t : features.targets) {
      if (map_.find(t.target_id) && !pending.homographies.count({camera_id, t.target_id})) return false;
    }
  }
  return true;
}

std::vector<InstantResult> FusionCore::poll(std::int64_t now_ns) {
  std::vector<InstantResult> results;
  std::optional<std::int64_t> ready_until;
  for (const auto& [stamp, pending] : pending_) {
    if (complete(pending, now_ns) || now_ns >= pending.first_arrival_ns + options_.wait_timeout_ns) ready_until = stamp;
  }
  if (!ready_until) return results;
  while (!pending_.empty() && pending_.begin()->first <= *ready_until) {
    const Pending pending = std::move(pending_.begin()->second);
    pending_.erase(pending_.begin());
    results.push_back(estimate(pending));
  }
  return results;
}

std::vector<InstantResult> FusionCore::flush() {
  std::vector<InstantResult> results;
  while (!pending_.empty()) {
    const Pending pending = std::move(pending_.begin()->second);
    pending_.erase(pending_.begin());
    results.push_back(estimate(pending));
  }
  return results;
}

std::optional<std::int64_t> FusionCore::nextDeadline() const {
  std::optional<std::int64_t> deadline;
  for (const auto& [stamp, pending] : pending_) {
    (void)stamp;
    const std::int64_t d = pending.first_arrival_ns + options_.wait_timeout_ns;
    if (!deadline || d < *deadline) deadline = d;
  }
  return deadline;
}

InstantResult FusionCore::estimate(const Pending& pending) {
  InstantResult result;
  result.stamp_ns = pending.stamp_ns;
  result.counters.push_back("processed.instants");
  result.cameras = static_cast<int>(pending.features.size());
  result.homographies = static_cast<int>(pending.homographies.size());
  last_estimated_ns_ = std::max(last_estimated_ns_.value_or(pending.stamp_ns), pending.stamp_ns);

  std::vector<Seen> seen;
  for (const auto& [camera_id, features] : pending.features) {
    const Camera& camera = cameras_.at(camera_id);
    for (const auto& t : features.targets) {
      const mapping::MapEntry* entry = map_.find(t.target_id);
      if (!entry) {
        result.counters.push_back("dropped.unknown_target");
        continue;
      }
      Seen s;
      s.camera = &camera;
      s.target_id = t.target_id;
      s.entry = entry;
      for (int k = 0; k < 4; ++k) {
        s.corners_px[k] = Eigen::Vector2d(t.corners_px[2 * k], t.corners_px[2 * k + 1]);
        const double* c = &t.corner_covariance_px2[static_cast<size_t>(4 * k)];
        s.covariances_px2[k] << c[0], c[1], c[2], c[3];
        // A covariance that is not positive definite would break the weights: floor it.
        if (!(s.covariances_px2[k].determinant() > 0) || !(s.covariances_px2[k](0, 0) > 0)) {
          s.covariances_px2[k] = Eigen::Matrix2d::Identity();
        }
      }
      const auto h = pending.homographies.find({camera_id, t.target_id});
      if (h != pending.homographies.end()) s.homography = &h->second;
      s.localizer = map_.localizer(t.target_id);
      seen.push_back(s);
    }
  }
  std::vector<std::size_t> localizing;
  for (std::size_t i = 0; i < seen.size(); ++i)
    if (seen[i].localizer) localizing.push_back(i);
  if (localizing.empty()) {
    result.counters.push_back(seen.empty() ? "skipped.no_target" : "skipped.no_localizing_target");
    return result;
  }

  result.seed = seedEstimate(seen, localizing, result.counters);
  std::optional<Pose> start;
  if (previous_pose_ && pending.stamp_ns - previous_pose_->first <= options_.previous_pose_max_age_ns) {
    start = previous_pose_->second;
  } else if (result.seed) {
    start = result.seed->T_G_V;
  }
  result.rig = rigEstimate(seen, localizing, start, result.counters);

  const std::optional<VehicleEstimate>& selected = options_.primary == Estimator::kRig ? result.rig : result.seed;
  const std::optional<VehicleEstimate>& other = options_.primary == Estimator::kRig ? result.seed : result.rig;
  const VehicleEstimate* primary = nullptr;
  if (selected) {
    primary = &*selected;
    result.primary_from = options_.primary;
  } else if (other) {
    primary = &*other;
    result.primary_from = options_.primary == Estimator::kRig ? Estimator::kSeed : Estimator::kRig;
    result.counters.push_back(std::string("fallback.primary_from_") + toString(*result.primary_from));
  }
  if (!primary) {
    result.counters.push_back("skipped.no_estimate");
    return result;
  }
  result.poses.push_back(poseMessage(*primary, options_.source_id, pending.stamp_ns));
  if (result.rig && (options_.primary != Estimator::kRig))
    result.poses.push_back(poseMessage(*result.rig, options_.rig_source_id, pending.stamp_ns));
  if (result.seed && (options_.primary != Estimator::kSeed))
    result.poses.push_back(poseMessage(*result.seed, options_.seed_source_id, pending.stamp_ns));
  result.counters.push_back("processed.poses");
  previous_pose_ = std::make_pair(pending.stamp_ns, primary->T_G_V);

  chain(seen, *primary, *result.primary_from, localizing, pending.stamp_ns, result);
  return result;
}

std::optional<VehicleEstimate> FusionCore::rigEstimate(const std::vector<Seen>& seen,
                                                       const std::vector<std::size_t>& use,
                                                       const std::optional<Pose>& start,
                                                       std::vector<std::string>& counters) const {
  if (use.empty()) return std::nullopt;
  const PoseModel model = options_.air_vehicle ? PoseModel::kFull6Dof : PoseModel::kPlanar3Dof;
  auto planeStart = [&]() -> std::optional<Pose> {
    for (std::size_t i : use) {
      const Seen& s = seen[i];
      const auto plane = geometry::estimatePlanePose(
          planeCorners(s.entry->info), geometry::Points2(s.corners_px.begin(), s.corners_px.end()), s.camera->K);
      if (!plane.ok()) continue;
      return s.localizer->T_G_T * plane.T_C_T.inverse() * s.camera->T_V_C.inverse();
    }
    return std::nullopt;
  };
  auto solveFrom = [&](const Pose& initial_any) -> std::optional<geometry::PoseEstimate> {
    const Pose initial = options_.air_vehicle ? initial_any : geometry::planarPose(initial_any, 0.0);
    std::vector<PoseObservation> observations;
    observations.reserve(4 * use.size());
    for (std::size_t i : use) {
      const Seen& s = seen[i];
      const Pose T_C_G = (initial * s.camera->T_V_C).inverse();
      const auto corners = mapping::targetCorners(s.entry->info);
      for (int k = 0; k < 4; ++k) {
        PoseObservation o;
        o.K = s.camera->K;
        o.T_camera = s.camera->T_V_C;
        o.point = s.localizer->T_G_T * corners[static_cast<size_t>(k)];
        o.pixel_px = s.corners_px[k];
        o.covariance_px = s.covariances_px2[k] + targetPixelCovariance(s.localizer->covariance, s.localizer->T_G_T,
                                                                       corners[static_cast<size_t>(k)], T_C_G, s.camera->K);
        observations.push_back(o);
      }
    }
    auto estimate = geometry::estimateBodyPose(observations, initial, model);
    if (!estimate.ok() || estimate.rms_px > options_.max_rms_px) return std::nullopt;
    return estimate;
  };
  std::optional<geometry::PoseEstimate> estimate;
  if (start) estimate = solveFrom(*start);
  if (!estimate) {
    const auto plane = planeStart();
    if (plane) estimate = solveFrom(*plane);
  }
  if (!estimate) {
    counters.push_back("dropped.rig_failed");
    return std::nullopt;
  }
  VehicleEstimate out;
  out.T_G_V = estimate->T_G_B;
  out.covariance = symmetric(estimate->covariance);
  out.rms_px = estimate->rms_px;
  for (std::size_t i : use) {
    out.sources.push_back({seen[i].target_id, seen[i].camera->id, 0});
    out.depth = std::max(out.depth, seen[i].localizer->depth);
  }
  return out;
}

std::optional<VehicleEstimate> FusionCore::seedEstimate(const std::vector<Seen>& seen,
                                                        const std::vector<std::size_t>& use,
                                                        std::vector<std::string>& counters) const {
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Matrix3d> rotations;
  std::vector<Matrix6> covariances;
  VehicleEstimate out;
  for (std::size_t i : use) {
    const Seen& s = seen[i];
    if (!s.homography) continue;
    const msg::HomographyEstimate& h = *s.homography;
    const int candidate = seedCandidate(h);
    if (candidate < 0) continue;
    const auto& c = h.candidates[static_cast<size_t>(candidate)];
    const double d = h.reference_distance_m > 0 ? h.reference_distance_m : options_.reference_distance_m;
    const Pose T_Ccur_Cref = makePose(rowMajor3(c.R), d * Eigen::Vector3d(c.x_h[0], c.x_h[1], c.x_h[2]));  // eq. (26)
    if (!T_Ccur_Cref.matrix().allFinite()) continue;
    const Pose T_G_C = s.localizer->T_G_T * referenceCameraInTarget(d) * T_Ccur_Cref.inverse();
    Pose T_G_V = T_G_C * s.camera->T_V_C.inverse();  // eqs. (28)-(29) / (37)-(38), frame-correct
    if (!options_.air_vehicle) T_G_V = geometry::planarPose(T_G_V, 0.0);

    // Covariance: the corners' noise through homography and decomposition (first order), then the
    // target's own uncertainty.
    const auto corners_T = mapping::targetCorners(s.entry->info);
    const geometry::Points2 p_ref = referencePixels(corners_T, s.camera->K, d);
    Eigen::VectorXd x(8);
    Eigen::MatrixXd input_covariance = Eigen::MatrixXd::Zero(8, 8);
    for (int k = 0; k < 4; ++k) {
      x.segment<2>(2 * k) = s.corners_px[k];
      input_covariance.block<2, 2>(2 * k, 2 * k) = s.covariances_px2[k];
    }
    const Pose T_G_V0 = T_G_V;
    const Eigen::Matrix3d R_chosen = rowMajor3(c.R);
    const bool air = options_.air_vehicle;
    bool failed = false;
    const auto f = [&](const Eigen::VectorXd& pixels) -> Eigen::VectorXd {
      geometry::Points2 p_cur;
      for (int k = 0; k < 4; ++k) p_cur.push_back(pixels.segment<2>(2 * k));
      auto T = seedFromPixels(p_ref, p_cur, s.camera->K, d, s.localizer->T_G_T, s.camera->T_V_C, R_chosen);
      if (!T) {
        failed = true;
        return Eigen::VectorXd::Zero(6);
      }
      if (!air) T = geometry::planarPose(*T, 0.0);
      return mapping::poseDifference(*T, T_G_V0);
    };
    Matrix6 covariance = geometry::propagateCovariance(f, x, input_covariance, 1e-4);
    if (failed || !covariance.allFinite()) {
      counters.push_back("seed.covariance_failed");
      continue;
    }
    const Matrix6 J = composeJacobian(s.localizer->T_G_T, T_G_V);
    covariance += J * s.localizer->covariance * J.transpose();
    if (!air) covariance = planarCovariance(covariance);
    positions.push_back(T_G_V.translation());
    rotations.push_back(T_G_V.linear());
    covariances.push_back(symmetric(covariance));
    out.sources.push_back({s.target_id, s.camera->id, static_cast<std::uint8_t>(s.camera->forward ? 2 : 3)});
    out.depth = std::max(out.depth, s.localizer->depth);
  }
  if (positions.empty()) return std::nullopt;
  // Information-weighted mean over the targets (the free degrees of freedom), on the manifold at the
  // first estimate; with three or more, the one farthest beyond χ² (99.9%) is dropped once (a wrong
  // decomposition candidate).
  std::vector<int> free = options_.air_vehicle ? std::vector<int>{0, 1, 2, 3, 4, 5} : std::vector<int>{0, 1, 5};
  const int m = static_cast<int>(free.size());
  const double gate = options_.air_vehicle ? 22.46 : 16.27;
  const Pose T0 = makePose(rotations[0], positions[0]);
  std::vector<Eigen::VectorXd> deltas;
  std::vector<Eigen::MatrixXd> informations;
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const Vector6 d6 = mapping::poseDifference(makePose(rotations[i], positions[i]), T0);
    Eigen::VectorXd d(m);
    Eigen::MatrixXd C(m, m);
    for (int a = 0; a < m; ++a) {
      d(a) = d6(free[static_cast<size_t>(a)]);
      for (int b = 0; b < m; ++b) C(a, b) = covariances[i](free[static_cast<size_t>(a)], free[static_cast<size_t>(b)]);
    }
    C += 1e-12 * Eigen::MatrixXd::Identity(m, m);
    deltas.push_back(d);
    informations.push_back(C.inverse());
  }
  std::vector<bool> keep(positions.size(), true);
  Eigen::VectorXd mean_delta;
  Eigen::MatrixXd information;
  for (int pass = 0; pass < 2; ++pass) {
    information = Eigen::MatrixXd::Zero(m, m);
    Eigen::VectorXd weighted = Eigen::VectorXd::Zero(m);
    for (std::size_t i = 0; i < deltas.size(); ++i) {
      if (!keep[i]) continue;
      information += informations[i];
      weighted += informations[i] * deltas[i];
    }
    mean_delta = information.ldlt().solve(weighted);
    if (pass == 1 || std::count(keep.begin(), keep.end(), true) < 3) break;
    double worst = gate;
    int worst_index = -1;
    for (std::size_t i = 0; i < deltas.size(); ++i) {
      const Eigen::VectorXd r = deltas[i] - mean_delta;
      const double d2 = r.dot(informations[i] * r);
      if (d2 > worst) {
        worst = d2;
        worst_index = static_cast<int>(i);
      }
    }
    if (worst_index < 0) break;
    keep[static_cast<size_t>(worst_index)] = false;
    counters.push_back("seed.outlier_dropped");
  }
  Vector6 step = Vector6::Zero();
  for (int a = 0; a < m; ++a) step(free[static_cast<size_t>(a)]) = mean_delta(a);
  out.T_G_V = mapping::applyPerturbation(step, T0);
  if (!options_.air_vehicle) out.T_G_V = geometry::planarPose(out.T_G_V, 0.0);
  const Eigen::MatrixXd covariance = information.inverse();
  out.covariance.setZero();
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < m; ++b) out.covariance(free[static_cast<size_t>(a)], free[static_cast<size_t>(b)]) = covariance(a, b);
  out.covariance = symmetric(out.covariance);
  std::vector<msg::PoseSource> kept_sources;
  for (std::size_t i = 0; i < keep.size(); ++i)
    if (keep[i]) kept_sources.push_back(out.sources[i]);
  out.sources = kept_sources;
  return out;
}

void FusionCore::chain(const std::vector<Seen>& seen, const VehicleEstimate& primary, Estimator from,
                       const std::vector<std::size_t>& localizing, std::int64_t stamp_ns, InstantResult& result) {
  std::set<std::uint64_t> targets;
  for (const auto& s : seen) targets.insert(s.target_id);
  std::map<std::vector<std::size_t>, std::optional<VehicleEstimate>> subset_poses;
  for (const std::uint64_t target_id : targets) {
    const mapping::MapEntry* entry = map_.find(target_id);
    if (!entry || entry->status == mapping::TargetStatus::kSurveyed) continue;
    // The vehicle pose from localizing targets other than this one and shallower than it.
    std::vector<std::size_t> subset;
    int depth = 0;
    for (std::size_t i : localizing) {
      if (seen[i].target_id == target_id || seen[i].localizer->depth >= entry->depth) continue;
      subset.push_back(i);
      depth = std::max(depth, seen[i].localizer->depth);
    }
    if (subset.empty() || !map_.accepts(target_id, depth)) continue;
    const VehicleEstimate* vehicle = &primary;
    if (subset != localizing) {
      auto it = subset_poses.find(subset);
      if (it == subset_poses.end()) {
        std::vector<std::string> ignored;
        it = subset_poses
                 .emplace(subset, from == Estimator::kRig ? rigEstimate(seen, subset, primary.T_G_V, ignored)
                                                          : seedEstimate(seen, subset, ignored))
                 .first;
      }
      if (!it->second) continue;
      vehicle = &*it->second;
    }
    const Pose& T_G_V = vehicle->T_G_V;

    std::vector<const Seen*> views;
    for (const auto& s : seen)
      if (s.target_id == target_id) views.push_back(&s);
    const auto corners_T = mapping::targetCorners(entry->info);
    mapping::TargetObservation observation;
    observation.stamp_ns = stamp_ns;
    observation.localizer_depth = depth;
    Matrix6 pixel_covariance;
    if (from == Estimator::kRig) {
      std::optional<Pose> initial;
      if (entry->observation_count > 0) initial = entry->T_G_T;
      std::vector<PoseObservation> observations;
      for (const Seen* v : views) {
        const Pose T_G_C = T_G_V * v->camera->T_V_C;
        if (!initial) {
          const auto plane = geometry::estimatePlanePose(
              planeCorners(entry->info), geometry::Points2(v->corners_px.begin(), v->corners_px.end()), v->camera->K);
          if (plane.ok()) initial = T_G_C * plane.T_C_T;
        }
        for (int k = 0; k < 4; ++k) {
          PoseObservation o;
          o.K = v->camera->K;
          o.T_camera = T_G_C;
          o.point = corners_T[static_cast<size_t>(k)];
          o.pixel_px = v->corners_px[k];
          o.covariance_px = v->covariances_px2[k];
          observations.push_back(o);
        }
      }
      if (!initial) {
        result.counters.push_back("chain.plane_pose_failed");
        continue;
      }
      const auto estimate = geometry::estimateTargetPose(observations, *initial, PoseModel::kFull6Dof);
      if (!estimate.ok() || estimate.rms_px > options_.max_target_rms_px) {
        result.counters.push_back("chain.target_pose_failed");
        continue;
      }
      observation.T_G_T = estimate.T_G_B;
      pixel_covariance = estimate.covariance;
    } else {
      // Case IV (eqs. (39)-(46)), through the plane homography of the new target in one camera.
      const Seen* v = nullptr;
      for (const Seen* candidate : views)
        if (candidate->homography) v = candidate;
      if (!v) {
        result.counters.push_back("chain.no_homography");
        continue;
      }
      const Eigen::Matrix3d G_plane = rowMajor3(v->homography->G_plane);
      if (!G_plane.allFinite() || G_plane.isZero(0)) {
        result.counters.push_back("chain.no_plane_homography");
        continue;
      }
      const Pose T_C_T = geometry::poseFromPlaneHomography(v->camera->K.inverse() * G_plane);
      double sigma2 = 0;
      for (const auto& c : v->covariances_px2) sigma2 += c.trace() / 8.0;
      const auto plane = geometry::estimatePlanePose(
          planeCorners(entry->info), geometry::Points2(v->corners_px.begin(), v->corners_px.end()), v->camera->K,
          std::sqrt(sigma2));
      if (!plane.ok() || !T_C_T.matrix().allFinite()) {
        result.counters.push_back("chain.plane_pose_failed");
        continue;
      }
      const Pose T_G_C = T_G_V * v->camera->T_V_C;
      observation.T_G_T = T_G_C * T_C_T;
      Matrix6 rotate = Matrix6::Zero();
      rotate.topLeftCorner<3, 3>() = T_G_C.linear();
      rotate.bottomRightCorner<3, 3>() = T_G_C.linear();
      pixel_covariance = rotate * plane.covariance * rotate.transpose();
    }
    const Matrix6 J = composeJacobian(T_G_V, observation.T_G_T);
    observation.common_covariance = symmetric(J * vehicle->covariance * J.transpose());
    observation.covariance = symmetric(pixel_covariance) + observation.common_covariance;
    const auto outcome = map_.observe(target_id, observation);
    if (outcome == mapping::ObserveResult::kFused) {
      result.changed_targets.push_back(target_id);
      result.counters.push_back("processed.target_observations");
    } else {
      result.counters.push_back(std::string("chain.") + mapping::toString(outcome));
    }
  }
}

msg::VehiclePose FusionCore::poseMessage(const VehicleEstimate& estimate, std::uint64_t source_id,
                                         std::int64_t stamp_ns) const {
  msg::VehiclePose pose;
  pose.vehicle_id = options_.vehicle_id;
  pose.source_id = source_id;
  pose.stamp_ns = stamp_ns;
  pose.T_G_V = toMessage(estimate.T_G_V);
  const Matrix6 c = symmetric(estimate.covariance);
  for (int k = 0; k < 36; ++k) pose.covariance[static_cast<size_t>(k)] = c(k / 6, k % 6);
  pose.sources = estimate.sources;
  return pose;
}

std::optional<msg::TargetEstimate> FusionCore::targetEstimate(std::uint64_t target_id, std::int64_t fallback_stamp_ns) const {
  const mapping::MapEntry* e = map_.find(target_id);
  if (!e || e->status == mapping::TargetStatus::kUnknown) return std::nullopt;
  msg::TargetEstimate out;
  out.target_id = target_id;
  out.source_id = options_.source_id;
  out.target_name = e->info.name;
  out.family = e->info.family;
  out.code = e->info.code;
  out.size_m = e->info.width_m;
  out.stamp_ns = e->stamp_ns > 0 ? e->stamp_ns : fallback_stamp_ns;
  out.T_G_T = toMessage(e->T_G_T);
  const Matrix6 c = symmetric(e->covariance);
  for (int k = 0; k < 36; ++k) out.covariance[static_cast<size_t>(k)] = c(k / 6, k % 6);
  switch (e->status) {
    case mapping::TargetStatus::kSurveyed: out.status = msg::TargetStatus::kSurveyed; break;
    case mapping::TargetStatus::kChained: out.status = msg::TargetStatus::kChained; break;
    case mapping::TargetStatus::kCalibrated: out.status = msg::TargetStatus::kCalibrated; break;
    default: out.status = msg::TargetStatus::kUnknown; break;
  }
  out.observation_count = static_cast<std::uint32_t>(e->observation_count);
  out.revision = e->revision;
  return out;
}

}  // namespace daisy::services::fusion
