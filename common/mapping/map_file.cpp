#include "mapping/map_file.hpp"

#include <signal.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include <cstdio>

#include "runtime/atomic_file.hpp"
#include "runtime/ids.hpp"

namespace daisy::mapping {
namespace {

using nlohmann::json;
constexpr const char* kFormat = "daisy-target-map/2";
constexpr const char* kFormatWithoutChecksum = "daisy-target-map/1";

/// FNV-1a 64 of the targets' compact JSON, as 16 hex digits: finds a torn or damaged file (not tampering).
std::string checksumOf(const json& targets) { return digestToHex(runtime::stableId(targets.dump())); }

json matrixToJson(const Matrix6& M) {
  json a = json::array();
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) a.push_back(M(r, c));
  return a;
}

/// Throws std::runtime_error naming the field.
Matrix6 matrixFromJson(const json& a, const std::string& field) {
  if (!a.is_array() || a.size() != 36) throw std::runtime_error(field + ": must be an array of 36 numbers");
  Matrix6 M;
  for (int k = 0; k < 36; ++k) {
    if (!a[static_cast<size_t>(k)].is_number()) throw std::runtime_error(field + ": must be an array of 36 numbers");
    M(k / 6, k % 6) = a[static_cast<size_t>(k)].get<double>();
  }
  return M;
}

template <class T>
T required(const json& o, const char* key, const std::string& path) {
  if (!o.contains(key)) throw std::runtime_error(path + "." + key + ": missing");
  try {
    return o.at(key).get<T>();
  } catch (const json::exception&) {
    throw std::runtime_error(path + "." + key + ": wrong type");
  }
}

}  // namespace

std::string mapToJson(const TargetMap& map) {
  json targets = json::array();
  for (const auto& [id, e] : map.entries()) {
    const Eigen::Quaterniond q(e.T_G_T.linear());
    const Eigen::Vector3d& t = e.T_G_T.translation();
    targets.push_back({{"id", id},
                       {"name", e.info.name},
                       {"family", e.info.family},
                       {"code", e.info.code},
                       {"width_m", e.info.width_m},
                       {"height_m", e.info.height_m},
                       {"status", toString(e.status)},
                       {"position", {t.x(), t.y(), t.z()}},
                       {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}},
                       {"covariance", matrixToJson(e.covariance)},
                       {"information", matrixToJson(e.information)},
                       {"common_covariance", matrixToJson(e.common_covariance)},
                       {"observations", e.observation_count},
                       {"revision", e.revision},
                       {"depth", e.depth},
                       {"stamp_ns", e.stamp_ns}});
  }
  const std::string checksum = checksumOf(targets);
  return json{{"format", kFormat}, {"checksum", checksum}, {"targets", targets}}.dump(1);
}

MapLoadResult mapFromJson(const std::string& text, const std::string& source_name, const PromotionRule& rule) {
  MapLoadResult result{false, {}, TargetMap(rule)};
  try {
    const json doc = json::parse(text);
    if (!doc.is_object()) throw std::runtime_error("must be a JSON object");
    const std::string format = required<std::string>(doc, "format", "");
    if (format != kFormat && format != kFormatWithoutChecksum) {
      throw std::runtime_error(std::string("format: must be \"") + kFormat + "\" (or \"" + kFormatWithoutChecksum +
                               "\"), not \"" + format + "\"");
    }
    if (!doc.contains("targets") || !doc["targets"].is_array()) throw std::runtime_error("targets: must be an array");
    const json& targets = doc["targets"];
    for (size_t i = 0; i < targets.size(); ++i) {
      const std::string path = "targets[" + std::to_string(i) + "]";
      const json& o = targets[i];
      if (!o.is_object()) throw std::runtime_error(path + ": must be an object");
      MapEntry e;
      e.info.target_id = required<std::uint64_t>(o, "id", path);
      e.info.name = required<std::string>(o, "name", path);
      e.info.family = required<std::string>(o, "family", path);
      e.info.code = required<std::uint32_t>(o, "code", path);
      e.info.width_m = required<double>(o, "width_m", path);
      e.info.height_m = required<double>(o, "height_m", path);
      const auto status = targetStatusFromString(required<std::string>(o, "status", path));
      if (!status) throw std::runtime_error(path + ".status: must be unknown, surveyed, chained or calibrated");
      e.status = *status;
      const auto p = required<std::vector<double>>(o, "position", path);
      const auto q = required<std::vector<double>>(o, "quaternion_wxyz", path);
      if (p.size() != 3) throw std::runtime_error(path + ".position: must have 3 numbers");
      if (q.size() != 4) throw std::runtime_error(path + ".quaternion_wxyz: must have 4 numbers");
      const Eigen::Quaterniond quaternion(q[0], q[1], q[2], q[3]);
      if (!(std::abs(quaternion.norm() - 1.0) < 1e-6)) throw std::runtime_error(path + ".quaternion_wxyz: not a unit quaternion");
      e.T_G_T = Pose::Identity();
      e.T_G_T.linear() = quaternion.normalized().toRotationMatrix();
      e.T_G_T.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
      if (!e.T_G_T.matrix().allFinite()) throw std::runtime_error(path + ".position: not finite");
      e.covariance = matrixFromJson(o.value("covariance", json()), path + ".covariance");
      e.information = matrixFromJson(o.value("information", json()), path + ".information");
      e.common_covariance = matrixFromJson(o.value("common_covariance", json()), path + ".common_covariance");
      e.observation_count = required<int>(o, "observations", path);
      e.revision = required<std::uint64_t>(o, "revision", path);
      e.depth = required<int>(o, "depth", path);
      e.stamp_ns = required<std::int64_t>(o, "stamp_ns", path);
      if (e.observation_count < 0) throw std::runtime_error(path + ".observations: must be >= 0");
      result.map.restoreEntry(e);
    }
    // After the fields, so that a bad field is named; a file whose every field reads is still refused.
    if (format == kFormat) {
      const std::string checksum = required<std::string>(doc, "checksum", "");
      if (checksum != checksumOf(targets))
        throw std::runtime_error("checksum: " + checksum + " does not match the targets (" + checksumOf(targets) +
                                 "): the file is damaged");
    }
  } catch (const json::exception& ex) {
    result.error = source_name + ": " + ex.what();
    return result;
  } catch (const std::exception& ex) {
    result.error = source_name + ": " + ex.what();
    return result;
  }
  result.ok = true;
  return result;
}

MapLoadResult loadMapFile(const std::string& path, const PromotionRule& rule) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return MapLoadResult{false, path + ": no such file", TargetMap(rule)};
  std::stringstream buffer;
  buffer << in.rdbuf();
  return mapFromJson(buffer.str(), path, rule);
}

std::string previousSnapshotOf(const std::string& path) { return path + ".previous"; }

std::string saveMapFile(const TargetMap& map, const std::string& path) {
  return runtime::writeFileAtomically(path, mapToJson(map), previousSnapshotOf(path));
}

namespace {

/// A process killed while it wrote `path` left `<path>.tmp.<pid>` (runtime/atomic_file.hpp); the next
/// start removes those whose process is gone, so that repeated crashes do not fill the folder.
void removeStaleTemporaries(const std::string& path, std::vector<std::string>& removed) {
  const std::filesystem::path file(path);
  const std::filesystem::path folder = file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
  const std::string prefix = file.filename().string() + ".tmp.";
  std::error_code ec;
  for (const auto& item : std::filesystem::directory_iterator(folder, ec)) {
    const std::string name = item.path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string pid_text = name.substr(prefix.size());
    if (pid_text.empty() || pid_text.find_first_not_of("0123456789") != std::string::npos) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(pid_text));
    if (::kill(pid, 0) == 0 || errno != ESRCH) continue;  // its writer may still be at it
    std::error_code remove_ec;
    std::filesystem::remove(item.path(), remove_ec);
    removed.push_back(item.path().string() + ": left by a writer that died mid-write (pid " + pid_text + "), " +
                    (remove_ec ? "could not be removed: " + remove_ec.message() : "removed"));
  }
}

}  // namespace

MapStart loadMapForStart(const std::string& path, const PromotionRule& rule, std::int64_t now_s) {
  MapStart start{TargetMap(rule), {}, {}, {}};
  removeStaleTemporaries(path, start.removed);
  for (const std::string& candidate : {path, previousSnapshotOf(path)}) {
    std::error_code ec;
    if (!std::filesystem::exists(candidate, ec)) continue;
    MapLoadResult loaded = loadMapFile(candidate, rule);
    if (loaded.ok) {
      start.map = std::move(loaded.map);
      start.loaded_from = candidate;
      return start;
    }
    // Set aside, never loaded again nor overwritten by the next save: someone may want to look at it.
    const std::string aside = candidate + ".damaged-" + std::to_string(now_s);
    std::filesystem::rename(candidate, aside, ec);
    start.notes.push_back(loaded.error + (ec ? "; could not be set aside: " + ec.message() : "; set aside as " + aside));
  }
  return start;
}

}  // namespace daisy::mapping
