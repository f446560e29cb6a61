#pragma once
/// The fleet's fused target map: every source's (vehicle's) latest published estimate of every target
/// (the records of daisy/map/targets), and per target one fused estimate computed from them alone. The
/// fused map is a deterministic function of the set of records held: records are kept per target in
/// source-id order, a newer record of a source replaces an older one by a total order (revision, then
/// stamp, then content), and a target is fused again from all its records, in that order, whenever one
/// of them changes. Two robots holding the same records therefore hold the same fused map, bit for bit (same
/// build: the arithmetic is the same code), whatever order the records came in; digest() says so in 64
/// bits.
///
/// Per target (the rule, DESIGN.md "Fleet map"):
/// - Surveyed: a record with status surveyed (the site's survey, published by every robot of the site)
///   is the fused pose, never replaced by estimates. Several surveyed records: the one of smallest source
///   id; a surveyed record off it by more than 1 mm or 1 mrad is a conflict. Estimates of a surveyed target
///   are gated against it and reported, not fused.
/// - Otherwise the records of the best status held (calibrated, else chained) are the candidates. The
///   consistency gate: d² = (x_i ⊖ x_r)ᵀ (P_i + P_r)⁻¹ (x_i ⊖ x_r) ≤ gate_chi2 against a reference r. The
///   reference is the first candidate, by (position variance, source id), whose consistent set holds more
///   than half of the candidates; when none does, the one with the largest set. Candidates outside that
///   set are conflicts: kept, reported, never averaged in. Records of a lower status are gated against the
///   fused estimate: consistent ones are held, the others conflicts.
/// - The consistent candidates are combined by their information with covariance intersection
///   (P⁻¹ = Σ w_i P_i⁻¹, x = P Σ w_i P_i⁻¹ x_i on the tangent space at the reference, weights w_i ∝ 1/tr P_i,
///   Franken & Hüpper 2005), unless the best single candidate's covariance has the smaller trace, which is
///   then taken as it is. Covariance intersection is consistent whatever the correlation between the
///   estimates: two robots chained from the same calibrated target share its error, and an information
///   sum would count it twice. The price: independent estimates gain less than they could.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mapping/map_record.hpp"

namespace daisy::mapping {

/// χ²(6) at 99.9%: a consistent record fails the gate once in a thousand.
constexpr double kMapGateChi2 = 22.458;

/// What the fused map made of one record.
enum class RecordRole {
  kFused,       ///< combined into the fused estimate (or the surveyed pose it is)
  kHeld,        ///< consistent, but of a lower status than the fused estimate's
  kConflict,    ///< failed the consistency gate
};
/// "fused", "held", "conflict".
const char* toString(RecordRole role);

/// One target of the fused map.
struct FusedTarget {
  TargetStatus status = TargetStatus::kUnknown;  ///< of the fused records (kUnknown: nothing to fuse)
  Pose T_G_T = Pose::Identity();
  Matrix6 covariance = Matrix6::Zero();  ///< zero for surveyed targets
  /// Every record of the target by source id, and what the fused estimate made of it.
  std::vector<std::pair<std::uint64_t, RecordRole>> roles;
  /// FNV-1a 64 of the entry's canonical bytes (status, pose, covariance, roles).
  std::uint64_t digest = 0;

  bool localizes() const { return status == TargetStatus::kSurveyed || status == TargetStatus::kCalibrated; }
  int conflicts() const;
};

enum class RecordResult {
  kStored,     ///< new or newer: the target was fused again
  kNotNewer,   ///< the source's record held is newer or the same
  kInvalid,    ///< not finite, or an estimate whose covariance is not positive definite
};
const char* toString(RecordResult result);

/// A record as the fused map holds it: with its information (P⁻¹), computed once when it arrives.
struct HeldRecord {
  ExternalEstimate estimate;
  Matrix6 information = Matrix6::Zero();  ///< zero for surveyed records
};

class FusedMap {
 public:
  explicit FusedMap(double gate_chi2 = kMapGateChi2) : gate_chi2_(gate_chi2) {}

  /// Stores `record` as its source's record of `target_id` when it is newer than the one held, and
  /// fuses the target again.
  RecordResult insert(std::uint64_t target_id, const ExternalEstimate& record);

  const FusedTarget* find(std::uint64_t target_id) const;
  const std::map<std::uint64_t, FusedTarget>& targets() const { return fused_; }
  /// The records of `target_id` by source id; nullptr when none.
  const std::map<std::uint64_t, HeldRecord>* records(std::uint64_t target_id) const;

  /// XOR over the targets of FNV-1a 64 of (id, target digest): independent of order, and kept up to date
  /// on every insert, so reading it costs nothing however large the map.
  std::uint64_t digest() const { return digest_; }
  std::size_t recordCount() const { return record_count_; }
  /// Records failing the gate, over all targets.
  std::size_t conflictCount() const { return conflict_count_; }
  double gateChi2() const { return gate_chi2_; }

 private:
  void fuse(std::uint64_t target_id);

  double gate_chi2_;
  std::map<std::uint64_t, std::map<std::uint64_t, HeldRecord>> records_;
  std::map<std::uint64_t, FusedTarget> fused_;
  std::size_t record_count_ = 0;
  std::size_t conflict_count_ = 0;
  std::uint64_t digest_ = 0;
};

/// 16 lower-case hex digits.
std::string digestToHex(std::uint64_t digest);

}  // namespace daisy::mapping
