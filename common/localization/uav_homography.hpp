#pragma once
/// What the mothership's homography service hands its fusion service per drone and image of the
/// mothership's camera (the UAV paper, seeds/001, eqs. (32)-(33)): the corners of the drone's target and
/// of the reference object F*, now (I) and in the a-priori image (I_R), and the three homographies
///   G: p_i ~ G p*_i (within I), G_rd: p_rd,i ~ G_rd p*_r,i (within I_R), G_r: p*_r,i ~ G_r p*_i (I to I_R),
/// each with its known-normal decomposition (what the relations take) and its free decomposition's
/// candidates (for people and recordings). runtime/localization_messages converts it to and from
/// daisy/uav/homography field for field, so a sample read off the wire gives the fusion service what the
/// in-process one does.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "geometry/uav_regulation.hpp"
#include "localization/target_view.hpp"

namespace daisy::localization {

/// Whether a drone's homographies, or its regulation errors, could be computed.
enum class UavTrack {
  kTracked,
  kLost,       ///< the drone's target or the reference object is not in the image
  kAmbiguous,  ///< a homography, a decomposition or the errors' uncertainty came out unusable
};
const char* toString(UavTrack track);
inline constexpr std::array<UavTrack, 3> kUavTracks{UavTrack::kTracked, UavTrack::kLost, UavTrack::kAmbiguous};

/// One solution of a Euclidean homography's decomposition, H = R + x_h nᵀ (the paper's frames), with the
/// RMS distance (px) at which A H A⁻¹ carries the points.
struct UavDecompositionCandidate {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d x_h = Eigen::Vector3d::Zero();
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  double reprojection_error_px = 0;
  bool visible = false;  ///< every point in front of both cameras
};

/// One of a sample's three homographies.
struct UavPlaneHomography {
  Eigen::Matrix3d G = Eigen::Matrix3d::Zero();  ///< projective (pixels)
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();  ///< Euclidean A⁻¹ G A, middle singular value 1
  std::array<double, 4> alpha{};                ///< depth ratios of the four points
  UavDecompositionCandidate known_normal;       ///< the solution with the plane's known normal
  std::vector<UavDecompositionCandidate> candidates;  ///< the free decomposition, at most 8
  int chosen_index = -1;  ///< the free candidate nearest the known normal, -1 when none
  double margin_rad = 0;  ///< runner-up's normal angle minus the chosen one's
};

struct UavHomographySample {
  std::uint64_t uav_id = 0;
  std::uint64_t camera_id = 0;   ///< the mothership's camera
  std::uint64_t vehicle_id = 0;  ///< the mothership
  std::int64_t stamp_ns = 0;
  std::uint64_t sequence_number = 0;
  UavTrack status = UavTrack::kTracked;
  std::string detail;  ///< why it is not tracked
  std::optional<TargetView> drone;      ///< p_i in I, when seen
  std::optional<TargetView> reference;  ///< p*_i in I, when seen
  TargetView desired;                   ///< p_rd,i in I_R
  TargetView reference_apriori;         ///< p*_r,i in I_R
  Eigen::Matrix3d R_star_r = Eigen::Matrix3d::Identity();  ///< F* to I_R, the paper's frames
  double reference_depth_m = 0;                            ///< z*_r1
  UavPlaneHomography G, G_rd, G_r;                         ///< set when tracked
};

/// The sample's four point sets as geometry::uav takes them (an unseen view's corners are zero).
geometry::uav::UavImagePoints imagePointsOf(const UavHomographySample& sample);
/// The sample's homographies with their known-normal decompositions (one solution each) as
/// geometry::uav::regulationErrorFromHomographies takes them; kBadHomography with the sample's detail
/// when it is not tracked.
geometry::uav::UavHomographies homographiesOf(const UavHomographySample& sample);

}  // namespace daisy::localization
