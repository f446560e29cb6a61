#include "localization/uav_homography.hpp"

#include <limits>

namespace daisy::localization {
namespace {

geometry::HomographyDecomposition knownNormalDecomposition(const UavPlaneHomography& plane) {
  geometry::HomographySolution solution;
  solution.R = plane.known_normal.R;
  solution.t = plane.known_normal.x_h;
  solution.n = plane.known_normal.n;
  solution.positive_depth = plane.known_normal.visible;
  geometry::HomographyDecomposition d;
  d.solutions = {solution};
  d.chosen = 0;
  d.H = plane.H;
  d.depth_ratios.assign(plane.alpha.begin(), plane.alpha.end());
  d.margin_rad = std::numeric_limits<double>::infinity();
  d.status = geometry::DecompositionStatus::kOk;
  return d;
}

}  // namespace

const char* toString(UavTrack track) {
  switch (track) {
    case UavTrack::kTracked:
      return "tracked";
    case UavTrack::kLost:
      return "lost";
    case UavTrack::kAmbiguous:
      return "ambiguous";
  }
  return "unknown";
}

geometry::uav::UavImagePoints imagePointsOf(const UavHomographySample& sample) {
  const TargetView unseen;
  return {pixelsOf(sample.drone.value_or(unseen)), pixelsOf(sample.reference.value_or(unseen)),
          pixelsOf(sample.desired), pixelsOf(sample.reference_apriori)};
}

geometry::uav::UavHomographies homographiesOf(const UavHomographySample& sample) {
  geometry::uav::UavHomographies out;
  if (sample.status != UavTrack::kTracked) {
    out.status = geometry::uav::RegulationStatus::kBadHomography;
    out.detail = sample.detail;
    return out;
  }
  out.G = sample.G.G;
  out.G_rd = sample.G_rd.G;
  out.G_r = sample.G_r.G;
  out.H = knownNormalDecomposition(sample.G);
  out.H_rd = knownNormalDecomposition(sample.G_rd);
  out.H_r = knownNormalDecomposition(sample.G_r);
  out.status = geometry::uav::RegulationStatus::kOk;
  return out;
}

}  // namespace daisy::localization
