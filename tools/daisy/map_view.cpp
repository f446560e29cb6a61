#include "map_view.hpp"

#include <cmath>
#include <cstdio>

#include "mapping/map_file.hpp"

namespace daisy::tools {
namespace {

template <typename... Values>
std::string format(const char* pattern, Values... values) {
  char line[256];
  std::snprintf(line, sizeof line, pattern, values...);
  return line;
}

std::string nameOf(const NamedFusedMap& fused, std::uint64_t id) {
  const auto it = fused.names.find(id);
  return it != fused.names.end() && !it->second.empty() ? it->second : format("%016llx", static_cast<unsigned long long>(id));
}

}  // namespace

MapFileView fusedMapFromFile(const std::string& path) {
  MapFileView view;
  mapping::MapLoadResult loaded = mapping::loadMapFile(path);
  if (!loaded.ok) {
    view.error = loaded.error;
    return view;
  }
  view.ok = true;
  for (const auto& [id, entry] : loaded.map.entries()) {
    view.fused.names[id] = entry.info.name;
    if (entry.status == mapping::TargetStatus::kUnknown) continue;
    mapping::ExternalEstimate record;
    record.source_id = 0;
    record.status = entry.status;
    record.T_G_T = entry.T_G_T;
    record.covariance = entry.covariance;
    record.observation_count = entry.observation_count;
    record.revision = entry.revision;
    record.stamp_ns = entry.stamp_ns;
    if (view.fused.map.insert(id, record) == mapping::RecordResult::kInvalid) ++view.fused.refused;
  }
  return view;
}

std::string formatDigest(const mapping::FusedMap& map) {
  return format("%s %zu targets, %zu records, %zu in conflict\n", mapping::digestToHex(map.digest()).c_str(),
                map.targets().size(), map.recordCount(), map.conflictCount());
}

std::string formatFusedMap(const NamedFusedMap& fused) {
  std::string out = formatDigest(fused.map);
  if (fused.refused > 0) out += format("%zu records refused (not finite, or a covariance not positive definite)\n", fused.refused);
  out += format("%-20s %-10s %9s %9s %9s %8s %8s  %s\n", "target", "status", "x (m)", "y (m)", "z (m)", "σp (mm)",
                "σr (deg)", "records");
  std::string conflicts;
  for (const auto& [id, target] : fused.map.targets()) {
    const Eigen::Vector3d p = target.T_G_T.translation();
    int counts[3] = {0, 0, 0};
    for (const auto& [source, role] : target.roles) ++counts[static_cast<int>(role)];
    std::string roles = format("%d fused", counts[0]);
    if (counts[1]) roles += format(", %d held", counts[1]);
    if (counts[2]) roles += format(", %d in conflict", counts[2]);
    out += format("%-20s %-10s %9.4f %9.4f %9.4f %8.2f %8.3f  %s\n", nameOf(fused, id).c_str(),
                  mapping::toString(target.status), p.x(), p.y(), p.z(),
                  mapping::largestSigma(target.covariance.topLeftCorner<3, 3>()) * 1e3,
                  mapping::largestSigma(target.covariance.bottomRightCorner<3, 3>()) * 180 / M_PI, roles.c_str());
    const auto* records = fused.map.records(id);
    for (const auto& [source, role] : target.roles) {
      if (role != mapping::RecordRole::kConflict) continue;
      const mapping::ExternalEstimate& r = records->at(source).estimate;
      const mapping::Vector6 d = mapping::poseDifference(r.T_G_T, target.T_G_T);
      conflicts += format("  %s: source %016llx (%s, %d observations, revision %llu) is %.1f mm and %.2f deg off\n",
                          nameOf(fused, id).c_str(), static_cast<unsigned long long>(source), mapping::toString(r.status),
                          r.observation_count, static_cast<unsigned long long>(r.revision), d.head<3>().norm() * 1e3,
                          d.tail<3>().norm() * 180 / M_PI);
    }
  }
  if (!conflicts.empty())
    out += format("records in conflict (failing the gate d² <= %.1f, kept, not fused):\n", fused.map.gateChi2()) + conflicts;
  return out;
}

}  // namespace daisy::tools
