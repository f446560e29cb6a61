#pragma once
/// The homography service's logic for a mothership (the UAV paper, seeds/001), without DDS: per image of
/// the mothership's camera and per drone, the homographies of eqs. (32)-(33) between the drone's target
/// and the reference object F*, in the current image I and in the a-priori image I_R (the goal):
///   G: p_i ~ G p*_i (within I), G_rd: p_rd,i ~ G_rd p*_r,i (within I_R), G_r: p*_r,i ~ G_r p*_i (I to I_R),
/// each with its Euclidean homography decomposed with the plane's known normal (what the relations take,
/// geometry::uav::uavHomographies) and freely (every candidate, the one nearest the known normal chosen).
/// The sample (localization/uav_homography.hpp) carries the four images' corners and R*_r, so the fusion
/// service needs nothing else.
///
/// R*_r, the rotation of F* in I_R (Remark 1), is the goal's when it knows it (a goal rendered from a
/// scenario does), else the pose of F* in the goal image from its corners and known size; z*_r1 always
/// comes from that pose.

#include <vector>

#include "geometry/uav_regulation.hpp"
#include "homography/uav_goal.hpp"
#include "localization/target_view.hpp"
#include "localization/uav_homography.hpp"
#include "localization/uav_site.hpp"

namespace daisy::services::homography {

using localization::UavDrone;
using localization::UavSite;

class UavHomographyCore {
 public:
  /// Throws std::invalid_argument when the reference object's pose in I_R cannot be found from the goal.
  UavHomographyCore(UavSite site, UavGoal goal);

  /// One sample per drone for an image of the mothership's camera (others: none): tracked, lost (the
  /// drone's target or F* not in the image) or ambiguous (a homography could not be estimated).
  std::vector<localization::UavHomographySample> onFeatures(const localization::FrameObservations& features) const;

  const UavSite& site() const { return site_; }
  const UavGoal& goal() const { return goal_; }
  /// T_IR_F*: the reference object in I_R (daisy's target frame).
  const geometry::Pose& referenceInGoal() const { return T_IR_Fstar_; }

 private:
  UavSite site_;
  UavGoal goal_;
  geometry::Pose T_IR_Fstar_ = geometry::Pose::Identity();
  Eigen::Matrix3d R_star_r_ = Eigen::Matrix3d::Identity();  ///< the paper's frames
  double z_star_r1_ = 0;
};

}  // namespace daisy::services::homography
