#include "mapping/fused_map.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <limits>
#include <tuple>

#include "runtime/ids.hpp"

namespace daisy::mapping {
namespace {

/// A surveyed record further from the chosen survey than this is a conflict (two sites disagree).
constexpr double kSurveyedToleranceM = 1e-3;
constexpr double kSurveyedToleranceRad = 1e-3;

/// Appends the bytes of values to a canonical buffer (the digest's and the tie-break's input).
class Bytes {
 public:
  template <typename T>
  void add(const T& value) {
    const auto* p = reinterpret_cast<const char*>(&value);
    text_.append(p, sizeof value);
  }
  void add(const Pose& T) {
    for (int k = 0; k < 3; ++k) add(T.translation()(k));
    Eigen::Quaterniond q(T.linear());
    if (q.w() < 0) q.coeffs() = -q.coeffs();  // one of q, -q
    add(q.w()), add(q.x()), add(q.y()), add(q.z());
  }
  void add(const Matrix6& M) {
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) add(M(r, c));
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

std::string contentOf(const ExternalEstimate& e) {
  Bytes b;
  b.add(static_cast<int>(e.status));
  b.add(e.T_G_T);
  b.add(e.covariance);
  b.add(e.observation_count);
  return b.text();
}

/// Whether `a` replaces `b` as a source's record: a total order, so arrival order does not matter.
bool newer(const ExternalEstimate& a, const ExternalEstimate& b) {
  if (a.revision != b.revision) return a.revision > b.revision;
  if (a.stamp_ns != b.stamp_ns) return a.stamp_ns > b.stamp_ns;
  return contentOf(a) > contentOf(b);
}

double positionVariance(const ExternalEstimate& e) { return e.covariance.topLeftCorner<3, 3>().trace(); }

/// Mahalanobis d² between two estimates, covariances summed.
double distance2(const Pose& a, const Matrix6& Pa, const Pose& b, const Matrix6& Pb) {
  const Vector6 d = poseDifference(a, b);
  const Eigen::LDLT<Matrix6> S(Pa + Pb);
  if (S.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  return d.dot(S.solve(d));
}

bool sameSurvey(const Pose& a, const Pose& b) {
  const Vector6 d = poseDifference(a, b);
  return d.head<3>().norm() <= kSurveyedToleranceM && d.tail<3>().norm() <= kSurveyedToleranceRad;
}

int rank(TargetStatus s) {
  switch (s) {
    case TargetStatus::kSurveyed: return 3;
    case TargetStatus::kCalibrated: return 2;
    case TargetStatus::kChained: return 1;
    case TargetStatus::kUnknown: return 0;
  }
  return 0;
}

/// Covariance intersection of `set` (fast weights ∝ 1/tr P), linearised at `reference`; or the single
/// record of smallest covariance trace when that is smaller than the intersection's.
void combine(const std::vector<const HeldRecord*>& set, const ExternalEstimate& reference, FusedTarget& out) {
  const ExternalEstimate* best = &set.front()->estimate;
  for (const auto* r : set)
    if (r->estimate.covariance.trace() < best->covariance.trace()) best = &r->estimate;
  out.T_G_T = best->T_G_T;
  out.covariance = best->covariance;
  if (set.size() < 2) return;
  double weight_sum = 0;
  for (const auto* r : set) weight_sum += 1.0 / r->estimate.covariance.trace();
  Matrix6 information = Matrix6::Zero();
  Vector6 weighted = Vector6::Zero();
  for (const auto* r : set) {
    const double w = (1.0 / r->estimate.covariance.trace()) / weight_sum;
    information += w * r->information;
    weighted += w * r->information * poseDifference(r->estimate.T_G_T, reference.T_G_T);
  }
  information = 0.5 * (information + information.transpose());
  const Eigen::LLT<Matrix6> llt(information);
  if (llt.info() != Eigen::Success) return;
  Matrix6 covariance = llt.solve(Matrix6::Identity());
  covariance = 0.5 * (covariance + covariance.transpose());
  // Equal covariances give the intersection that covariance (to rounding): then its mean, the average.
  if (covariance.trace() > best->covariance.trace() * (1 + 1e-9)) return;
  out.T_G_T = applyPerturbation(covariance * weighted, reference.T_G_T);
  out.covariance = covariance;
}

/// A target's term of the map's digest.
std::uint64_t targetTerm(std::uint64_t target_id, std::uint64_t target_digest) {
  Bytes b;
  b.add(target_id), b.add(target_digest);
  return runtime::stableId(b.text());
}

}  // namespace

const char* toString(RecordRole role) {
  switch (role) {
    case RecordRole::kFused: return "fused";
    case RecordRole::kHeld: return "held";
    case RecordRole::kConflict: return "conflict";
  }
  return "?";
}

const char* toString(RecordResult result) {
  switch (result) {
    case RecordResult::kStored: return "stored";
    case RecordResult::kNotNewer: return "not_newer";
    case RecordResult::kInvalid: return "invalid";
  }
  return "?";
}

int FusedTarget::conflicts() const {
  int n = 0;
  for (const auto& [source, role] : roles) n += role == RecordRole::kConflict;
  return n;
}

RecordResult FusedMap::insert(std::uint64_t target_id, const ExternalEstimate& record) {
  if (!record.T_G_T.matrix().allFinite() || !record.covariance.allFinite()) return RecordResult::kInvalid;
  if (record.status == TargetStatus::kUnknown) return RecordResult::kInvalid;
  Matrix6 information = Matrix6::Zero();
  if (record.status != TargetStatus::kSurveyed) {
    // A covariance as sent: symmetric (a record is never symmetrised here) and positive definite.
    if (!positiveDefinite(record.covariance) || !record.covariance.isApprox(record.covariance.transpose(), 1e-9))
      return RecordResult::kInvalid;
    information = record.covariance.llt().solve(Matrix6::Identity());
  }
  auto& by_source = records_[target_id];
  const auto it = by_source.find(record.source_id);
  if (it != by_source.end() && !newer(record, it->second.estimate)) return RecordResult::kNotNewer;
  if (it == by_source.end()) ++record_count_;
  HeldRecord& held = by_source[record.source_id];
  held.estimate = record;
  held.information = information;
  fuse(target_id);
  return RecordResult::kStored;
}

const FusedTarget* FusedMap::find(std::uint64_t target_id) const {
  const auto it = fused_.find(target_id);
  return it == fused_.end() ? nullptr : &it->second;
}

const std::map<std::uint64_t, HeldRecord>* FusedMap::records(std::uint64_t target_id) const {
  const auto it = records_.find(target_id);
  return it == records_.end() ? nullptr : &it->second;
}

void FusedMap::fuse(std::uint64_t target_id) {
  const auto& by_source = records_.at(target_id);
  FusedTarget out;
  std::map<std::uint64_t, RecordRole> roles;

  int best_rank = 0;
  for (const auto& [source, r] : by_source) best_rank = std::max(best_rank, rank(r.estimate.status));
  std::vector<const HeldRecord*> candidates;
  for (const auto& [source, r] : by_source)
    if (rank(r.estimate.status) == best_rank) candidates.push_back(&r);

  if (best_rank == rank(TargetStatus::kSurveyed)) {
    const ExternalEstimate& survey = candidates.front()->estimate;  // smallest source id
    out.status = TargetStatus::kSurveyed;
    out.T_G_T = survey.T_G_T;
    for (const auto* r : candidates)
      roles[r->estimate.source_id] = sameSurvey(r->estimate.T_G_T, survey.T_G_T) ? RecordRole::kFused : RecordRole::kConflict;
  } else {
    // The reference: the first by (position variance, source id) whose consistent set is a majority.
    std::vector<const HeldRecord*> order = candidates;
    std::stable_sort(order.begin(), order.end(), [](const auto* a, const auto* b) {
      return std::make_tuple(positionVariance(a->estimate), a->estimate.source_id) <
             std::make_tuple(positionVariance(b->estimate), b->estimate.source_id);
    });
    const HeldRecord* reference = nullptr;
    std::vector<const HeldRecord*> consistent;
    for (const auto* ref : order) {
      const ExternalEstimate& r = ref->estimate;
      std::vector<const HeldRecord*> set;
      for (const auto* c : candidates) {
        const ExternalEstimate& e = c->estimate;
        if (c == ref || distance2(e.T_G_T, e.covariance, r.T_G_T, r.covariance) <= gate_chi2_) set.push_back(c);
      }
      if (set.size() > consistent.size()) reference = ref, consistent = std::move(set);
      if (2 * consistent.size() > candidates.size()) break;
    }
    out.status = reference->estimate.status;
    combine(consistent, reference->estimate, out);
    for (const auto* c : candidates) roles[c->estimate.source_id] = RecordRole::kConflict;
    for (const auto* c : consistent) roles[c->estimate.source_id] = RecordRole::kFused;
  }
  const Matrix6 fused_covariance = out.status == TargetStatus::kSurveyed ? Matrix6::Zero() : out.covariance;
  for (const auto& [source, r] : by_source) {
    if (roles.count(source)) continue;
    roles[source] = distance2(r.estimate.T_G_T, r.estimate.covariance, out.T_G_T, fused_covariance) <= gate_chi2_
                        ? RecordRole::kHeld
                        : RecordRole::kConflict;
  }
  out.roles.assign(roles.begin(), roles.end());

  Bytes b;
  b.add(static_cast<int>(out.status));
  b.add(out.T_G_T);
  b.add(out.covariance);
  for (const auto& [source, role] : out.roles) b.add(source), b.add(static_cast<int>(role));
  out.digest = runtime::stableId(b.text());

  auto it = fused_.find(target_id);
  if (it != fused_.end()) {
    conflict_count_ -= static_cast<std::size_t>(it->second.conflicts());
    digest_ ^= targetTerm(target_id, it->second.digest);
  }
  conflict_count_ += static_cast<std::size_t>(out.conflicts());
  digest_ ^= targetTerm(target_id, out.digest);
  fused_[target_id] = std::move(out);
}

std::string digestToHex(std::uint64_t digest) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(digest));
  return hex;
}

}  // namespace daisy::mapping
