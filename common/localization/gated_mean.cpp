#include "localization/gated_mean.hpp"

#include <Eigen/Dense>
#include <algorithm>

#include "geometry/pose_estimation.hpp"
#include "mapping/target_map.hpp"

namespace daisy::localization {

double disagreement(const PoseWithCovariance& a, const PoseWithCovariance& b, bool planar) {
  const std::vector<int> free = planar ? std::vector<int>{0, 1, 5} : std::vector<int>{0, 1, 2, 3, 4, 5};
  const int m = static_cast<int>(free.size());
  const mapping::Vector6 d6 = mapping::poseDifference(a.T, b.T);
  Eigen::VectorXd r(m);
  Eigen::MatrixXd S(m, m);
  for (int i = 0; i < m; ++i) {
    r(i) = d6(free[static_cast<size_t>(i)]);
    for (int j = 0; j < m; ++j)
      S(i, j) = a.covariance(free[static_cast<size_t>(i)], free[static_cast<size_t>(j)]) +
                b.covariance(free[static_cast<size_t>(i)], free[static_cast<size_t>(j)]);
  }
  S += kInformationRegularization * Eigen::MatrixXd::Identity(m, m);
  return r.dot(S.ldlt().solve(r));
}

GatedMean gatedMean(const std::vector<PoseWithCovariance>& estimates, bool planar) {
  GatedMean out;
  if (estimates.empty()) return out;
  const std::vector<int> free = planar ? std::vector<int>{0, 1, 5} : std::vector<int>{0, 1, 2, 3, 4, 5};
  const int m = static_cast<int>(free.size());
  const double gate = planar ? kChi2Gate3Dof : kChi2Gate6Dof;
  const Pose& T0 = estimates.front().T;
  std::vector<Eigen::VectorXd> deltas;
  std::vector<Eigen::MatrixXd> informations;
  for (const auto& e : estimates) {
    const mapping::Vector6 d6 = mapping::poseDifference(e.T, T0);
    Eigen::VectorXd d(m);
    Eigen::MatrixXd C(m, m);
    for (int a = 0; a < m; ++a) {
      d(a) = d6(free[static_cast<size_t>(a)]);
      for (int b = 0; b < m; ++b)
        C(a, b) = e.covariance(free[static_cast<size_t>(a)], free[static_cast<size_t>(b)]);
    }
    C += kInformationRegularization * Eigen::MatrixXd::Identity(m, m);
    deltas.push_back(d);
    informations.push_back(C.inverse());
  }
  out.kept.assign(estimates.size(), true);
  Eigen::VectorXd mean_delta;
  Eigen::MatrixXd information;
  for (int pass = 0; pass < 2; ++pass) {
    information = Eigen::MatrixXd::Zero(m, m);
    Eigen::VectorXd weighted = Eigen::VectorXd::Zero(m);
    for (std::size_t i = 0; i < deltas.size(); ++i) {
      if (!out.kept[i]) continue;
      information += informations[i];
      weighted += informations[i] * deltas[i];
    }
    mean_delta = information.ldlt().solve(weighted);
    if (pass == 1 || std::count(out.kept.begin(), out.kept.end(), true) < 3) break;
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
    out.kept[static_cast<size_t>(worst_index)] = false;
  }
  mapping::Vector6 step = mapping::Vector6::Zero();
  for (int a = 0; a < m; ++a) step(free[static_cast<size_t>(a)]) = mean_delta(a);
  out.T = mapping::applyPerturbation(step, T0);
  if (planar) out.T = geometry::planarPose(out.T, 0.0);
  const Eigen::MatrixXd covariance = information.inverse();
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < m; ++b)
      out.covariance(free[static_cast<size_t>(a)], free[static_cast<size_t>(b)]) = covariance(a, b);
  out.covariance = symmetric(out.covariance);
  return out;
}

}  // namespace daisy::localization
