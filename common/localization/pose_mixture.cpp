#include "localization/pose_mixture.hpp"

#include <algorithm>
#include <cmath>

#include "mapping/target_map.hpp"

namespace daisy::localization {

PoseMixture mixPoses(const std::vector<PoseCandidate>& candidates, double min_weight) {
  const auto best =
      std::min_element(candidates.begin(), candidates.end(),
                       [](const PoseCandidate& a, const PoseCandidate& b) { return a.cost < b.cost; });
  std::vector<double> weights;
  std::vector<mapping::Vector6> deltas;
  double total = 0;
  for (const PoseCandidate& c : candidates) {
    const double w = std::exp(-0.5 * (c.cost - best->cost));
    weights.push_back(w >= min_weight ? w : 0);
    deltas.push_back(mapping::poseDifference(c.T_G_V, best->T_G_V));
    total += weights.back();
  }
  mapping::Vector6 mean = mapping::Vector6::Zero();
  for (std::size_t i = 0; i < candidates.size(); ++i) mean += weights[i] / total * deltas[i];
  PoseMixture out;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (weights[i] == 0) continue;
    const mapping::Vector6 d = deltas[i] - mean;
    out.covariance += weights[i] / total * (candidates[i].covariance + d * d.transpose());
  }
  out.covariance = symmetric(out.covariance);
  out.T_G_V = mapping::applyPerturbation(mean, best->T_G_V);
  out.other_weight = 1 - 1 / total;
  return out;
}

}  // namespace daisy::localization
