#include "localization/target_view.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace daisy::localization {

bool isFinite(const TargetView& view) {
  for (int k = 0; k < 4; ++k)
    if (!view.corners_px[k].allFinite() || !view.covariances_px2[k].allFinite()) return false;
  return true;
}

double meanCornerSigma(const TargetView& view) {
  double sum = 0;
  for (const auto& C : view.covariances_px2) sum += C.trace();
  return std::sqrt(std::max(sum / 8.0, 1e-6));
}

Eigen::Matrix2d usableCornerCovariance(const Eigen::Matrix2d& covariance) {
  if (covariance.determinant() > 0 && covariance(0, 0) > 0) return covariance;
  return Eigen::Matrix2d::Identity();
}

}  // namespace daisy::localization
