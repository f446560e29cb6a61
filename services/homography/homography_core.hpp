#pragma once
/// The homography service's logic, without DDS: per frame of one vehicle's cameras and per target
/// seen, the homographies of the greenhouse paper's method (seeds/000, section 3, eqs. (20)-(29)).
///
/// For a target T of the site, seen by camera C with intrinsics K (undistorted corners p_i):
/// - G_plane: target plane (x, y of s_i, metres, target frame) -> current pixels, from the four corners.
///   Always computed when the corners allow it.
/// - When T is calibrated (surveyed in the site, or surveyed/calibrated on daisy/map/targets):
///   the reference view Cref of T (the paper's I_RF): T_T_Cref = [Rx(pi), (0, 0, d*)], on T's printed
///   side, optical axis along -z_T; reference pixels p*_i = K project(T_Cref_T s_i) with the current
///   camera's K; G = G_cur_ref (reference -> current pixels, eq. (27)); H = K⁻¹ G K scaled to middle
///   singular value 1 with the sign of positive depth; every decomposition candidate {R, x_h, n}
///   (eq. (25)); the chosen one by the normal prior n = (0, 0, 1) in Cref (the decomposition's n points
///   from the camera to the plane: nᵀ m̄* = d*), for a ground vehicle together with the planar
///   constraint (the vehicle's z axis is G's z axis and its origin on the floor).
///   The chosen candidate gives T_Ccur_Cref = [R, d* x_h] (eq. (26)), so
///   T_G_Ccur = T_G_T * T_T_Cref * T_Ccur_Cref⁻¹ (see cameraInTarget()).
///
/// Not thread-safe: one caller at a time (the node serializes).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "geometry/camera.hpp"
#include "runtime/pose_message.hpp"
#include "runtime/site_cameras.hpp"
#include "scenario/scenario.hpp"
#include "transport/messages.hpp"

namespace daisy::services::homography {

using geometry::Pose;

/// One target of the site: what any service may know of it.
struct SiteTarget {
  std::uint64_t target_id = 0;  ///< runtime::targetKey(family, code)
  std::string name;
  std::string family;      ///< "apriltag36h11" or "colour"
  std::uint32_t code = 0;  ///< tag code or colour index
  /// Corners s_i in the target frame (DESIGN.md order), z = 0.
  std::array<Eigen::Vector3d, 4> corners_T{};
  /// T_G_T when the site says the target is surveyed; never set for the others (simulator truth).
  std::optional<Pose> surveyed_T_G_T;
};

/// The targets of a scenario (site). Only `surveyed: true` targets carry their pose.
std::vector<SiteTarget> siteTargets(const scenario::Scenario& site);

using runtime::siteCameras;  // common/runtime/site_cameras.hpp

struct HomographyCoreOptions {
  /// Frames of other vehicles are ignored.
  std::uint64_t vehicle_id = 0;
  /// Ground vehicle: the planar constraint takes part in the choice of candidate.
  bool ground_vehicle = true;
  /// d*: distance of the reference camera to the target plane (m), > 0.
  double reference_distance_m = 2.0;
  /// A frame older than (or as old as) its camera's last one is dropped ("dropped.out_of_order_frame",
  /// e.g. a stale frame), unless the camera's stream restarted (a simulator restarted on a fixed epoch, or
  /// one that ran ahead of the clock): the frame is at least `restart_back_ns` older than the last one and
  /// either within `restart_window_ns` of the wall clock `now_ns` given to processFrame, or only older
  /// frames came for `restart_after_ns` of wall-clock time. Without a clock (now_ns = 0), never.
  std::int64_t restart_back_ns = 1'000'000'000;
  std::int64_t restart_window_ns = 2'000'000'000;
  std::int64_t restart_after_ns = 3'000'000'000;
};

/// The options for vehicle `vehicle_name` of `site` (its id and kind). Throws std::invalid_argument
/// naming the vehicle when the site has no such vehicle.
HomographyCoreOptions coreOptionsFor(const scenario::Scenario& site, const std::string& vehicle_name,
                                     double reference_distance_m);

/// What process() did with a frame, besides the estimates.
struct FrameResult {
  std::vector<msg::HomographyEstimate> estimates;
  /// Dotted health counter names to add 1 to: "processed.frames", "dropped.unknown_camera",
  /// "dropped.unknown_target", "ignored.other_vehicle", ... (runtime::Health::count).
  std::vector<std::string> counters;
};

/// Outcome of setCamera / setTarget.
enum class UpdateStatus {
  kAccepted,
  kOtherVehicle,   ///< a camera of another vehicle (ignored)
  kInvalid,        ///< unusable values (non-positive focal length, non-unit quaternion, ...)
  kUnknownTarget,  ///< a target that is not in the site
  kNotNewer,       ///< an older (or the same) revision of what this source already sent
};
const char* toString(UpdateStatus status);

class HomographyCore {
 public:
  HomographyCore(const HomographyCoreOptions& options, std::vector<SiteTarget> site);

  /// Intrinsics and mounting of one camera of this vehicle (daisy/camera/info). Replaces an earlier one.
  UpdateStatus setCamera(const msg::CameraInfo& info);
  /// One source's estimate of one target (daisy/map/targets). Per source the newest revision counts;
  /// the target is calibrated when a source's newest estimate has status surveyed or calibrated:
  /// a surveyed estimate is preferred to a calibrated one, then the most recent stamp. A site's
  /// surveyed pose counts as surveyed and is overridden only by a surveyed map estimate.
  UpdateStatus setTarget(const msg::TargetEstimate& estimate);

  /// The homographies of every site target seen in `frame` (one estimate per distinct target id, in
  /// the frame's order). Empty for a frame of another vehicle, of an unknown camera, or out of order.
  /// `now_ns`: the wall clock (CLOCK_REALTIME, what stamps are in) for the restart rule; 0 for none.
  FrameResult processFrame(const msg::FrameFeatures& frame, std::int64_t now_ns = 0);
  /// processFrame(frame).estimates.
  std::vector<msg::HomographyEstimate> process(const msg::FrameFeatures& frame) {
    return processFrame(frame).estimates;
  }

  /// T_G_T of a calibrated target, nullopt when it is not calibrated (or not in the site).
  std::optional<Pose> calibratedPose(std::uint64_t target_id) const;
  const HomographyCoreOptions& options() const { return options_; }

 private:
  struct Camera {
    Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
    Eigen::Matrix3d K_inv = Eigen::Matrix3d::Identity();
    Pose T_V_C = Pose::Identity();
  };
  struct SourceEstimate {
    std::uint64_t revision = 0;
    std::int64_t stamp_ns = 0;
    msg::TargetStatus status = msg::TargetStatus::kUnknown;
    Pose T_G_T = Pose::Identity();
  };
  struct TargetState {
    SiteTarget site;
    std::map<std::uint64_t, SourceEstimate> sources;  ///< by source_id
    std::optional<Pose> T_G_T;                        ///< the pose in use, if calibrated
  };

  void chooseCalibration(TargetState& target);
  msg::HomographyEstimate estimate(const msg::FrameFeatures& frame, const msg::TargetObservation& observation,
                                   const Camera& camera, const TargetState& target) const;

  HomographyCoreOptions options_;
  std::map<std::uint64_t, TargetState> targets_;  ///< by target_id
  std::map<std::uint64_t, Camera> cameras_;       ///< by camera_id
  struct Stream {
    std::int64_t last_stamp_ns = 0;
    std::int64_t first_rejected_now_ns = 0;  ///< wall clock of the first drop since the last accepted frame
  };
  std::map<std::uint64_t, Stream> streams_;  ///< by camera_id
};

/// T_T_Cref = [Rx(pi), (0, 0, d)]: the reference camera of a target at distance d on its printed side.
Pose referenceCameraInTarget(double reference_distance_m);

/// T_T_Ccur from candidate `candidate` of `estimate`: T_T_Cref * T_Ccur_Cref⁻¹ with
/// T_Ccur_Cref = [R, d* x_h]. Then T_G_Ccur = T_G_T * cameraInTarget(...).
Pose cameraInTarget(const msg::HomographyEstimate& estimate, std::size_t candidate);

/// The reference pixels p*_i = K project(T_Cref_T s_i) of the four corners.
std::array<Eigen::Vector2d, 4> referencePixels(const std::array<Eigen::Vector3d, 4>& corners_T,
                                               const Eigen::Matrix3d& K, double reference_distance_m);

/// K of a CameraInfo (fx, fy, cx, cy, skew).
Eigen::Matrix3d intrinsicMatrix(const msg::CameraInfo& info);

using runtime::toPose;  // common/runtime/pose_message.hpp

}  // namespace daisy::services::homography
