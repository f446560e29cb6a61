#include "homography/homography_core.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "geometry/homography.hpp"
#include "geometry/homography_decomposition.hpp"
#include "runtime/ids.hpp"
#include "runtime/matrix_message.hpp"
#include "scenario/truth.hpp"

namespace daisy::services::homography {
namespace {

constexpr double kPi = 3.14159265358979323846;
/// Reprojection error reported for a candidate that puts a corner behind the current camera.
constexpr double kBehindCameraErrorPx = 1e6;
constexpr double kQuaternionTolerance = 1e-6;
constexpr const char* kNotCalibratedReason = "target not calibrated";

using runtime::asArray;
using runtime::rowMajor;

bool finitePose(const msg::Pose& pose) {
  for (const double v : pose.position_m)
    if (!std::isfinite(v)) return false;
  double norm2 = 0;
  for (const double v : pose.quaternion_wxyz) {
    if (!std::isfinite(v)) return false;
    norm2 += v * v;
  }
  return std::abs(std::sqrt(norm2) - 1.0) <= kQuaternionTolerance;
}

}  // namespace

const char* toString(UpdateStatus status) {
  switch (status) {
    case UpdateStatus::kAccepted:
      return "accepted";
    case UpdateStatus::kOtherVehicle:
      return "a camera of another vehicle";
    case UpdateStatus::kInvalid:
      return "invalid values";
    case UpdateStatus::kUnknownTarget:
      return "not a target of the site";
    case UpdateStatus::kNotNewer:
      return "not newer than the source's last estimate";
  }
  return "unknown";
}

std::vector<SiteTarget> siteTargets(const scenario::Scenario& site) {
  std::vector<SiteTarget> out;
  out.reserve(site.targets.size());
  for (const auto& target : site.targets) {
    SiteTarget t;
    t.name = target.id;
    if (target.family == scenario::TargetFamily::kAprilTag36h11) {
      t.family = std::string(runtime::kAprilTagFamily);
      t.code = static_cast<std::uint32_t>(target.code);
    } else {
      t.family = std::string(runtime::kColourFamily);
      t.code = static_cast<std::uint32_t>(target.colour);
    }
    t.target_id = runtime::targetKey(t.family, t.code);
    t.corners_T = scenario::targetCornersInTarget(target);
    if (target.surveyed) t.surveyed_T_G_T = target.T_G_T;
    out.push_back(std::move(t));
  }
  return out;
}

HomographyCoreOptions coreOptionsFor(const scenario::Scenario& site, const std::string& vehicle_name,
                                     double reference_distance_m) {
  for (const auto& vehicle : site.vehicles) {
    if (vehicle.id != vehicle_name) continue;
    HomographyCoreOptions options;
    options.vehicle_id = runtime::stableId(vehicle_name);
    options.ground_vehicle = vehicle.kind == scenario::VehicleKind::kGround;
    options.reference_distance_m = reference_distance_m;
    return options;
  }
  throw std::invalid_argument("no vehicle '" + vehicle_name + "' in scenario '" + site.name + "'");
}

Eigen::Matrix3d intrinsicMatrix(const msg::CameraInfo& info) {
  Eigen::Matrix3d K;
  K << info.fx_px, info.skew_px, info.cx_px, 0, info.fy_px, info.cy_px, 0, 0, 1;
  return K;
}

Pose referenceCameraInTarget(double reference_distance_m) {
  Pose T_T_Cref = Pose::Identity();
  T_T_Cref.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();  // Rx(pi)
  T_T_Cref.translation() = Eigen::Vector3d(0, 0, reference_distance_m);
  return T_T_Cref;
}

Pose cameraInTarget(const msg::HomographyEstimate& estimate, std::size_t candidate) {
  const auto& c = estimate.candidates.at(candidate);
  Pose T_Ccur_Cref = Pose::Identity();
  T_Ccur_Cref.linear() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(c.R.data());
  T_Ccur_Cref.translation() = estimate.reference_distance_m * Eigen::Vector3d(c.x_h[0], c.x_h[1], c.x_h[2]);
  return referenceCameraInTarget(estimate.reference_distance_m) * T_Ccur_Cref.inverse();
}

std::array<Eigen::Vector2d, 4> referencePixels(const std::array<Eigen::Vector3d, 4>& corners_T,
                                               const Eigen::Matrix3d& K, double reference_distance_m) {
  const Pose T_Cref_T = referenceCameraInTarget(reference_distance_m).inverse();
  std::array<Eigen::Vector2d, 4> out;
  for (std::size_t i = 0; i < 4; ++i) out[i] = (K * (T_Cref_T * corners_T[i])).hnormalized();
  return out;
}

HomographyCore::HomographyCore(const HomographyCoreOptions& options, std::vector<SiteTarget> site)
    : options_(options) {
  if (!(options_.reference_distance_m > 0) || !std::isfinite(options_.reference_distance_m))
    throw std::invalid_argument("reference distance must be a finite number > 0");
  for (auto& target : site) {
    const std::uint64_t id = target.target_id;
    TargetState state;
    state.site = std::move(target);
    if (!targets_.emplace(id, std::move(state)).second)
      throw std::invalid_argument("two site targets share the id of '" + targets_.at(id).site.name + "'");
    chooseCalibration(targets_.at(id));
  }
}

UpdateStatus HomographyCore::setCamera(const msg::CameraInfo& info) {
  if (info.vehicle_id != options_.vehicle_id) return UpdateStatus::kOtherVehicle;
  const bool finite = std::isfinite(info.fx_px) && std::isfinite(info.fy_px) && std::isfinite(info.cx_px) &&
                      std::isfinite(info.cy_px) && std::isfinite(info.skew_px);
  if (!finite || !(info.fx_px > 0) || !(info.fy_px > 0) || !finitePose(info.T_V_C))
    return UpdateStatus::kInvalid;
  Camera camera;
  camera.K = intrinsicMatrix(info);
  camera.K_inv = camera.K.inverse();
  camera.T_V_C = toPose(info.T_V_C);
  cameras_[info.camera_id] = camera;
  return UpdateStatus::kAccepted;
}

UpdateStatus HomographyCore::setTarget(const msg::TargetEstimate& estimate) {
  const auto it = targets_.find(estimate.target_id);
  if (it == targets_.end()) return UpdateStatus::kUnknownTarget;
  if (!finitePose(estimate.T_G_T)) return UpdateStatus::kInvalid;
  TargetState& target = it->second;
  const auto previous = target.sources.find(estimate.source_id);
  // A source's newest revision counts; a restarted source (revisions from 0 again) has newer stamps.
  if (previous != target.sources.end() && estimate.revision <= previous->second.revision &&
      estimate.stamp_ns <= previous->second.stamp_ns)
    return UpdateStatus::kNotNewer;
  SourceEstimate source;
  source.revision = estimate.revision;
  source.stamp_ns = estimate.stamp_ns;
  source.status = estimate.status;
  source.T_G_T = toPose(estimate.T_G_T);
  target.sources[estimate.source_id] = source;
  chooseCalibration(target);
  return UpdateStatus::kAccepted;
}

void HomographyCore::chooseCalibration(TargetState& target) {
  // Rank: surveyed before calibrated, then the newest stamp, then the highest revision.
  const SourceEstimate* best = nullptr;
  auto rank = [](const SourceEstimate& s) {
    return std::make_tuple(s.status == msg::TargetStatus::kSurveyed, s.stamp_ns, s.revision);
  };
  for (const auto& [source_id, estimate] : target.sources) {
    if (estimate.status != msg::TargetStatus::kSurveyed && estimate.status != msg::TargetStatus::kCalibrated)
      continue;
    if (best == nullptr || rank(estimate) > rank(*best)) best = &estimate;
  }
  if (best != nullptr && (best->status == msg::TargetStatus::kSurveyed || !target.site.surveyed_T_G_T)) {
    target.T_G_T = best->T_G_T;
  } else {
    target.T_G_T = target.site.surveyed_T_G_T;
  }
}

std::optional<Pose> HomographyCore::calibratedPose(std::uint64_t target_id) const {
  const auto it = targets_.find(target_id);
  if (it == targets_.end()) return std::nullopt;
  return it->second.T_G_T;
}

FrameResult HomographyCore::processFrame(const msg::FrameFeatures& frame, std::int64_t now_ns) {
  FrameResult result;
  if (frame.vehicle_id != options_.vehicle_id) {
    result.counters.emplace_back("ignored.other_vehicle");
    return result;
  }
  const auto camera = cameras_.find(frame.camera_id);
  if (camera == cameras_.end()) {
    result.counters.emplace_back("dropped.unknown_camera");
    return result;
  }
  const auto stream = streams_.find(frame.camera_id);
  if (stream != streams_.end() && frame.stamp_ns <= stream->second.last_stamp_ns) {
    Stream& s = stream->second;
    if (frame.stamp_ns == s.last_stamp_ns) {
      result.counters.emplace_back("dropped.duplicate_frame");
      return result;
    }
    if (now_ns != 0 && s.first_rejected_now_ns == 0) s.first_rejected_now_ns = now_ns;
    const bool live = now_ns != 0 && std::abs(now_ns - frame.stamp_ns) <= options_.restart_window_ns;
    const bool stalled = now_ns != 0 && now_ns - s.first_rejected_now_ns >= options_.restart_after_ns;
    const bool far_back = s.last_stamp_ns - frame.stamp_ns >= options_.restart_back_ns;
    if (!far_back || (!live && !stalled)) {
      result.counters.emplace_back("dropped.out_of_order_frame");
      return result;
    }
    result.counters.emplace_back("restarted.camera_stream");
  }
  streams_[frame.camera_id] = Stream{frame.stamp_ns, 0};
  result.counters.emplace_back("processed.frames");

  std::set<std::uint64_t> seen;
  result.estimates.reserve(frame.targets.size());
  for (const auto& observation : frame.targets) {
    const auto target = targets_.find(observation.target_id);
    if (target == targets_.end()) {
      result.counters.emplace_back("dropped.unknown_target");
      continue;
    }
    if (!seen.insert(observation.target_id).second) {
      result.counters.emplace_back("dropped.duplicate_target");
      continue;
    }
    result.estimates.push_back(estimate(frame, observation, camera->second, target->second));
    const auto& e = result.estimates.back();
    result.counters.emplace_back(e.chosen_index >= 0                       ? "estimates.chosen"
                                 : e.choice_reason == kNotCalibratedReason ? "estimates.not_calibrated"
                                                                           : "estimates.no_choice");
  }
  return result;
}

msg::HomographyEstimate HomographyCore::estimate(const msg::FrameFeatures& frame,
                                                 const msg::TargetObservation& observation,
                                                 const Camera& camera, const TargetState& target) const {
  const double d_ref = options_.reference_distance_m;
  msg::HomographyEstimate e;
  e.camera_id = frame.camera_id;
  e.target_id = observation.target_id;
  e.vehicle_id = frame.vehicle_id;
  e.stamp_ns = frame.stamp_ns;
  e.sequence_number = frame.sequence_number;
  e.reference_distance_m = d_ref;
  e.chosen_index = -1;

  geometry::Points2 p_cur(4), s_plane(4);
  for (std::size_t i = 0; i < 4; ++i) {
    p_cur[i] = Eigen::Vector2d(observation.corners_px[2 * i], observation.corners_px[2 * i + 1]);
    s_plane[i] = target.site.corners_T[i].head<2>();
  }
  const geometry::HomographyResult plane = geometry::estimateHomography(s_plane, p_cur);
  if (!plane.ok()) {
    e.choice_reason = std::string("degenerate corners: ") + geometry::toString(plane.status);
    return e;
  }
  e.G_plane = rowMajor(plane.G);
  if (!target.T_G_T) {
    e.choice_reason = kNotCalibratedReason;
    return e;
  }
  e.reference_camera_id = frame.camera_id;

  // Reference view I_RF of the target (greenhouse paper case I, eq. (17)): m̄*_i = T_Cref_T s_i.
  const Pose T_T_Cref = referenceCameraInTarget(d_ref);
  const Pose T_Cref_T = T_T_Cref.inverse();
  geometry::Points2 p_ref(4), m_ref(4), m_cur(4);
  std::array<Eigen::Vector3d, 4> mbar_ref;
  for (std::size_t i = 0; i < 4; ++i) {
    mbar_ref[i] = T_Cref_T * target.site.corners_T[i];
    m_ref[i] = mbar_ref[i].hnormalized();
    p_ref[i] = (camera.K * m_ref[i].homogeneous()).hnormalized();
    m_cur[i] = (camera.K_inv * p_cur[i].homogeneous()).hnormalized();
  }
  // Eq. (27): G_cur_ref from the reference and current pixels; H = A⁻¹ G A.
  const geometry::HomographyResult projective = geometry::estimateHomography(p_ref, p_cur);
  if (!projective.ok()) {
    e.choice_reason =
        std::string("degenerate reference homography: ") + geometry::toString(projective.status);
    return e;
  }
  e.G = rowMajor(projective.G);
  geometry::DecompositionOptions decomposition_options;
  decomposition_options.normal_prior = Eigen::Vector3d::UnitZ();  // π*'s normal in I_RF: nᵀ m̄* = d*
  const geometry::HomographyDecomposition decomposition = geometry::decomposeHomography(
      camera.K_inv * projective.G * camera.K, m_ref, m_cur, decomposition_options);
  if (decomposition.status == geometry::DecompositionStatus::kInvalidHomography) {
    e.choice_reason = std::string("decomposition: ") + geometry::toString(decomposition.status);
    return e;
  }
  e.H = rowMajor(decomposition.H);
  // Depth ratio z*/z of the target's centre, whose reference normalized coordinates are (0, 0): eq. (25).
  const double alpha = 1.0 / decomposition.H(2, 2);
  e.alpha = std::isfinite(alpha) ? alpha : 0.0;

  // Every candidate, with the reprojection of the reference points m̄*_i through T_Ccur_Cref = [R, d* x_h].
  const std::size_t count = std::min<std::size_t>(decomposition.solutions.size(), 8);
  std::vector<double> planar_cost(count, 0.0);
  for (std::size_t k = 0; k < count; ++k) {
    const auto& s = decomposition.solutions[k];
    msg::DecompositionCandidate c;
    c.R = rowMajor(s.R);
    c.x_h = asArray(s.t);
    c.n = asArray(s.n);
    double sum2 = 0;
    bool in_front = true;
    for (std::size_t i = 0; i < 4; ++i) {
      const Eigen::Vector3d q = s.R * mbar_ref[i] + d_ref * s.t;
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
    if (options_.ground_vehicle && c.visible) {
      // Planar constraint: V's z axis along G's, V's origin on the floor (greenhouse paper, section 3).
      const Pose T_G_V = *target.T_G_T * cameraInTarget(e, k) * camera.T_V_C.inverse();
      const double tilt = std::atan2(T_G_V.linear().col(2).head<2>().norm(), T_G_V.linear()(2, 2));
      planar_cost[k] = tilt + std::abs(T_G_V.translation().z()) / d_ref;
    }
  }

  switch (decomposition.status) {
    case geometry::DecompositionStatus::kPureRotation:
      if (!e.candidates.front().visible) {
        e.choice_reason = "pure rotation with corners behind the camera";
        return e;
      }
      e.chosen_index = 0;
      e.margin = kPi;
      e.choice_reason = "pure rotation: the camera is at the reference view's centre";
      return e;
    case geometry::DecompositionStatus::kNoPositiveDepth:
      e.choice_reason = std::string("decomposition: ") + geometry::toString(decomposition.status);
      return e;
    default:
      break;
  }
  const int by_normal = decomposition.chosen;
  if (!options_.ground_vehicle) {
    e.chosen_index = by_normal;
    e.margin = std::isfinite(decomposition.margin_rad) ? decomposition.margin_rad : kPi;
    e.choice_reason = "normal prior";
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
    e.choice_reason = "normal prior (planar constraint agrees)";
  } else {
    const auto c = static_cast<std::size_t>(chosen), n = static_cast<std::size_t>(by_normal);
    char buffer[256];
    std::snprintf(
        buffer, sizeof buffer,
        "planar constraint decided: candidate %d (normal error %.4f rad, planar %.4f) over the normal "
        "prior's %d (normal error %.4f rad, planar %.4f)",
        chosen, decomposition.solutions[c].normal_error_rad, planar_cost[c], by_normal,
        decomposition.solutions[n].normal_error_rad, planar_cost[n]);
    e.choice_reason = buffer;
  }
  return e;
}

}  // namespace daisy::services::homography
