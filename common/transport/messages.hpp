#pragma once
/// Plain C++ message structs for every daisy DDS topic (idl/daisy.idl), used by services.
/// This header includes no DDS header: the backends convert to and from the vendors' generated
/// types (common/transport/fastdds/, common/transport/cyclonedds/). SI units, int64 nanosecond
/// stamps, pixels with a _px suffix, matrices row-major, quaternions Hamilton w, x, y, z.

#include <array>
#include <cstdint>
#include <string>
#include <tuple>
#include <vector>

namespace daisy::msg {

/// T_a_b: position of b's origin in a (m) and rotation a <- b as a unit quaternion (w, x, y, z).
struct Pose {
  std::array<double, 3> position_m{0.0, 0.0, 0.0};
  std::array<double, 4> quaternion_wxyz{1.0, 0.0, 0.0, 0.0};
  auto tie() const { return std::tie(position_m, quaternion_wxyz); }
};

/// One camera frame (topic daisy/camera/<camera_id>/image). Unkeyed.
struct Image {
  std::uint64_t camera_id = 0;
  std::uint64_t vehicle_id = 0;
  std::int64_t stamp_ns = 0;
  std::uint64_t sequence_number = 0;
  std::uint32_t width_px = 0;
  std::uint32_t height_px = 0;
  std::uint32_t step_bytes = 0;  ///< bytes per row
  std::string encoding;          ///< "mono8", "rgb8", "bgr8", "mono16"
  std::vector<std::uint8_t> pixels;  ///< height_px * step_bytes bytes
  auto tie() const {
    return std::tie(camera_id, vehicle_id, stamp_ns, sequence_number, width_px, height_px, step_bytes,
                    encoding, pixels);
  }
};

/// Intrinsics, distortion, mounting T_V_C and image size of one camera (topic daisy/camera/info).
struct CameraInfo {
  std::uint64_t camera_id = 0;   ///< key
  std::uint64_t vehicle_id = 0;  ///< key
  std::string camera_name;
  std::int64_t stamp_ns = 0;
  std::uint32_t width_px = 0;
  std::uint32_t height_px = 0;
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  double skew_px = 0.0;
  std::vector<double> distortion;  ///< OpenCV order, at most 14 coefficients
  Pose T_V_C;
  auto tie() const {
    return std::tie(camera_id, vehicle_id, camera_name, stamp_ns, width_px, height_px, fx_px, fy_px,
                    cx_px, cy_px, skew_px, distortion, T_V_C);
  }
};

/// One target seen in one frame: corners (px) and each corner's 2x2 covariance (px^2, row-major).
struct TargetObservation {
  std::uint64_t target_id = 0;
  std::string family;
  std::uint32_t code = 0;
  std::array<double, 8> corners_px{};
  std::array<double, 16> corner_covariance_px2{};
  auto tie() const { return std::tie(target_id, family, code, corners_px, corner_covariance_px2); }
};

/// Every target seen in one frame of one camera (topic daisy/features).
struct FrameFeatures {
  std::uint64_t camera_id = 0;   ///< key
  std::uint64_t vehicle_id = 0;  ///< key
  std::int64_t stamp_ns = 0;
  std::uint64_t sequence_number = 0;
  std::vector<TargetObservation> targets;
  auto tie() const { return std::tie(camera_id, vehicle_id, stamp_ns, sequence_number, targets); }
};

/// One solution R, x_h = t / d*, n of the Euclidean homography decomposition H = R + x_h n^T.
struct DecompositionCandidate {
  std::array<double, 9> R{};
  std::array<double, 3> x_h{};
  std::array<double, 3> n{};
  double reprojection_error_px = 0.0;
  bool visible = false;
  auto tie() const { return std::tie(R, x_h, n, reprojection_error_px, visible); }
};

/// Homographies of one target in one frame (topic daisy/homography).
struct HomographyEstimate {
  std::uint64_t camera_id = 0;  ///< key
  std::uint64_t target_id = 0;  ///< key
  std::uint64_t vehicle_id = 0;
  std::uint64_t reference_camera_id = 0;
  std::int64_t stamp_ns = 0;
  std::uint64_t sequence_number = 0;
  std::array<double, 9> G{};  ///< projective homography (pixels)
  std::array<double, 9> H{};  ///< Euclidean homography A^-1 G A
  std::array<double, 9> G_plane{};  ///< target plane (m, target frame xy) -> current image (px)
  double alpha = 0.0;         ///< depth ratio
  double reference_distance_m = 0.0;  ///< d*: reference camera to target plane; x_h = t / d*
  std::vector<DecompositionCandidate> candidates;  ///< at most 8
  std::int32_t chosen_index = -1;
  double margin = 0.0;  ///< how much better the chosen candidate fits than the runner-up
  std::string choice_reason;
  auto tie() const {
    return std::tie(camera_id, target_id, vehicle_id, reference_camera_id, stamp_ns, sequence_number, G,
                    H, G_plane, alpha, reference_distance_m, candidates, chosen_index, margin, choice_reason);
  }
};

/// A target, camera and greenhouse-paper case (1..4) that contributed to a pose.
struct PoseSource {
  std::uint64_t target_id = 0;
  std::uint64_t camera_id = 0;
  std::uint8_t paper_case = 0;
  auto tie() const { return std::tie(target_id, camera_id, paper_case); }
};

/// Measured from the targets seen at the stamp, or coasted on the motion model with no target in view.
enum class PoseStatus : std::uint32_t { kMeasured, kCoasted };

/// T_G_V with its 6x6 covariance (x, y, z, rx, ry, rz; m^2, rad^2) (topic daisy/vehicle/pose).
struct VehiclePose {
  std::uint64_t vehicle_id = 0;  ///< key
  std::uint64_t source_id = 0;   ///< key: the estimator (service instance) that produced the pose
  std::int64_t stamp_ns = 0;
  Pose T_G_V;
  std::array<double, 36> covariance{};
  std::vector<PoseSource> sources;  ///< empty when coasted
  PoseStatus status = PoseStatus::kMeasured;
  double coasted_s = 0.0;  ///< coasted: time since the last measured pose
  auto tie() const {
    return std::tie(vehicle_id, source_id, stamp_ns, T_G_V, covariance, sources, status, coasted_s);
  }
};

/// A ground vehicle's wheel odometry (topic daisy/vehicle/odometry): the dead-reckoned pose T_O_V in the
/// odometry frame O and the twist of V (in V) over the interval since the previous sample, whose error has
/// `covariance` over (v, ω); the motion between two samples then has covariance covariance · Δt².
struct Odometry {
  std::uint64_t vehicle_id = 0;  ///< key
  std::uint64_t source_id = 0;   ///< key: the odometry source
  std::int64_t stamp_ns = 0;
  Pose T_O_V;
  std::array<double, 3> linear_mps{};
  std::array<double, 3> angular_radps{};
  std::array<double, 36> covariance{};
  auto tie() const { return std::tie(vehicle_id, source_id, stamp_ns, T_O_V, linear_mps, angular_radps, covariance); }
};

enum class TargetStatus : std::uint32_t { kUnknown, kSurveyed, kChained, kCalibrated, kRetired };

/// One source's (vehicle's) estimate of one target (topic daisy/map/targets).
struct TargetEstimate {
  std::uint64_t target_id = 0;  ///< key, with source_id
  std::uint64_t source_id = 0;  ///< key
  std::string target_name;
  std::string family;
  std::uint32_t code = 0;
  double size_m = 0.0;
  std::int64_t stamp_ns = 0;
  Pose T_G_T;
  std::array<double, 36> covariance{};
  TargetStatus status = TargetStatus::kUnknown;
  std::uint32_t observation_count = 0;
  std::uint64_t revision = 0;
  auto tie() const {
    return std::tie(target_id, source_id, target_name, family, code, size_m, stamp_ns, T_G_T, covariance,
                    status, observation_count, revision);
  }
};

enum class UavStatus : std::uint32_t { kTracked, kLost, kAmbiguous };

/// One homography of the UAV paper (eqs. (32)-(33)), its Euclidean homography and its decompositions.
struct UavPlaneHomography {
  std::array<double, 9> G{};      ///< projective (pixels)
  std::array<double, 9> H{};      ///< Euclidean A^-1 G A, middle singular value 1, positive depth
  std::array<double, 4> alpha{};  ///< depth ratios of the four points
  DecompositionCandidate known_normal;             ///< the solution with the plane's known normal
  std::vector<DecompositionCandidate> candidates;  ///< the free decomposition, at most 8
  std::int32_t chosen_index = -1;  ///< the candidate nearest the known normal
  double margin = 0.0;             ///< runner-up's normal angle minus the chosen one's (rad)
  auto tie() const { return std::tie(G, H, alpha, known_normal, candidates, chosen_index, margin); }
};

/// The three homographies of one drone in one image of a mothership's camera (topic daisy/uav/homography).
struct UavHomography {
  std::uint64_t uav_id = 0;     ///< key
  std::uint64_t camera_id = 0;  ///< key: the mothership's camera
  std::uint64_t vehicle_id = 0; ///< the mothership
  std::int64_t stamp_ns = 0;
  std::uint64_t sequence_number = 0;
  UavStatus status = UavStatus::kTracked;
  std::string detail;
  TargetObservation drone;              ///< p_i in I
  TargetObservation reference;          ///< p*_i in I
  TargetObservation desired;            ///< p_rd,i in I_R
  TargetObservation reference_apriori;  ///< p*_r,i in I_R
  std::array<double, 9> R_star_r{};     ///< F* -> I_R, the paper's frames
  double reference_depth_m = 0;         ///< z*_r1
  UavPlaneHomography G, G_rd, G_r;
  auto tie() const {
    return std::tie(uav_id, camera_id, vehicle_id, stamp_ns, sequence_number, status, detail, drone, reference,
                    desired, reference_apriori, R_star_r, reference_depth_m, G, G_rd, G_r);
  }
};

/// Regulation errors of one drone (UAV paper eqs. (36)-(41)), in I_R (topic daisy/uav/error).
struct UavError {
  std::uint64_t uav_id = 0;     ///< key
  std::uint64_t source_id = 0;  ///< key: the mothership that computed the errors
  std::int64_t stamp_ns = 0;    ///< stamp of the image the errors come from
  UavStatus status = UavStatus::kTracked;
  std::array<double, 3> e_v{};
  std::array<double, 3> e_omega{};
  std::array<double, 36> covariance{};  ///< of (e_v, e_omega)
  std::array<double, 9> R_prime{};      ///< F -> I_R, row-major
  std::array<double, 9> R_rd{};         ///< F at its desired pose -> I_R
  std::array<double, 3> m_e{};          ///< extended coordinates of point 1 in I_R, eq. (40)
  double reference_depth_m = 0;         ///< z*_r1
  std::vector<double> depth_ratios;     ///< at most 8
  std::string detail;
  auto tie() const {
    return std::tie(uav_id, source_id, stamp_ns, status, e_v, e_omega, covariance, R_prime, R_rd, m_e,
                    reference_depth_m, depth_ratios, detail);
  }
};

enum class CommandMode : std::uint32_t { kSteer, kHold };

/// A drone's velocity: twist of its target frame F, expressed in F (topic daisy/uav/command).
struct VelocityCommand {
  std::uint64_t uav_id = 0;     ///< key
  std::uint64_t source_id = 0;  ///< key: the servo instance
  std::int64_t stamp_ns = 0;    ///< stamp of the image the command comes from
  CommandMode mode = CommandMode::kHold;
  std::array<double, 3> linear_mps{};
  std::array<double, 3> angular_radps{};
  bool saturated = false;
  std::string reason;
  auto tie() const {
    return std::tie(uav_id, source_id, stamp_ns, mode, linear_mps, angular_radps, saturated, reason);
  }
};

enum class EntityKind : std::uint32_t { kVehicle, kCamera, kTarget, kUav };

/// Simulator ground truth of one entity (topic daisy/sim/truth).
struct SimTruth {
  std::uint64_t entity_id = 0;  ///< key
  std::uint64_t source_id = 0;  ///< key: the simulator instance
  EntityKind kind = EntityKind::kVehicle;
  std::string name;
  std::int64_t stamp_ns = 0;
  Pose T_G_E;
  std::array<double, 3> linear_velocity_mps{};
  std::array<double, 3> angular_velocity_radps{};
  auto tie() const {
    return std::tie(entity_id, source_id, kind, name, stamp_ns, T_G_E, linear_velocity_mps, angular_velocity_radps);
  }
};

/// A named counter of a service: frames processed, inputs dropped for one reason, ...
struct Counter {
  std::string name;
  std::uint64_t value = 0;
  auto tie() const { return std::tie(name, value); }
};

enum class ServiceState : std::uint32_t { kStarting, kRunning, kDegraded, kStopping };

/// Liveliness and health of one service instance (topic daisy/heartbeat).
struct Heartbeat {
  std::uint64_t service_id = 0;   ///< key
  std::uint64_t instance_id = 0;  ///< key: one run of the service
  std::string service_name;
  std::string host;
  std::uint32_t pid = 0;
  std::int64_t stamp_ns = 0;
  std::uint64_t sequence_number = 0;
  ServiceState state = ServiceState::kStarting;
  std::string detail;
  std::vector<Counter> counters;  ///< at most 64: processed and dropped-by-reason counts since start
  auto tie() const {
    return std::tie(service_id, instance_id, service_name, host, pid, stamp_ns, sequence_number, state, detail,
                    counters);
  }
};

#define DAISY_MSG_EQUALITY(T)                                                   \
  inline bool operator==(const T& a, const T& b) { return a.tie() == b.tie(); } \
  inline bool operator!=(const T& a, const T& b) { return !(a == b); }
DAISY_MSG_EQUALITY(Pose)
DAISY_MSG_EQUALITY(Image)
DAISY_MSG_EQUALITY(CameraInfo)
DAISY_MSG_EQUALITY(TargetObservation)
DAISY_MSG_EQUALITY(FrameFeatures)
DAISY_MSG_EQUALITY(DecompositionCandidate)
DAISY_MSG_EQUALITY(HomographyEstimate)
DAISY_MSG_EQUALITY(PoseSource)
DAISY_MSG_EQUALITY(VehiclePose)
DAISY_MSG_EQUALITY(Odometry)
DAISY_MSG_EQUALITY(TargetEstimate)
DAISY_MSG_EQUALITY(UavPlaneHomography)
DAISY_MSG_EQUALITY(UavHomography)
DAISY_MSG_EQUALITY(UavError)
DAISY_MSG_EQUALITY(VelocityCommand)
DAISY_MSG_EQUALITY(SimTruth)
DAISY_MSG_EQUALITY(Counter)
DAISY_MSG_EQUALITY(Heartbeat)
#undef DAISY_MSG_EQUALITY

}  // namespace daisy::msg
