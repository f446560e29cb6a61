#pragma once
/// Persistence of a vehicle's target map as JSON, written atomically (temp file in the same folder,
/// fsync, close, rename, fsync of the folder; runtime/atomic_file.hpp), so a kill -9 at any moment leaves
/// either the old or the new file, never a torn one; the snapshot before the last is kept beside it as
/// `<path>.previous`. A checksum finds a file damaged otherwise (a disk, a copy, a hand edit): at start
/// such a file is set aside and the previous snapshot is taken instead (loadMapForStart).
///
/// Format (one object): {"format": "daisy-target-map/2", "checksum": "<16 hex digits: FNV-1a 64 of the
/// targets array's compact JSON>", "targets": [{"id": <uint64>, "name": ...,
/// "family": ..., "code": N, "width_m": ..., "height_m": ..., "status": "surveyed|chained|calibrated|unknown",
/// "position": [x, y, z], "quaternion_wxyz": [w, x, y, z], "covariance": [36, row-major, (δt, δθ) in G],
/// "information": [36], "common_covariance": [36], "observations": N, "revision": N, "depth": N,
/// "stamp_ns": N}]}. Doubles are written with round-trip precision. "daisy-target-map/1" (the same without a
/// checksum) is still read: to edit a map by hand, make it that and leave the checksum out.

#include <cstdint>
#include <string>
#include <vector>

#include "mapping/target_map.hpp"

namespace daisy::mapping {

/// The map as JSON text.
std::string mapToJson(const TargetMap& map);

struct MapLoadResult {
  bool ok = false;
  /// What is wrong (file and field), empty when ok.
  std::string error;
  TargetMap map;
};

/// Parses JSON text written by mapToJson; `source_name` names the file in errors.
MapLoadResult mapFromJson(const std::string& text, const std::string& source_name, const PromotionRule& rule = {});

/// Reads a map file. A missing file is ok = false with error "<path>: no such file".
MapLoadResult loadMapFile(const std::string& path, const PromotionRule& rule = {});

/// `<path>.previous`: the snapshot before the newest.
std::string previousSnapshotOf(const std::string& path);

/// Writes `map` to `path` atomically, the file there before becoming previousSnapshotOf(path). Returns an
/// empty string on success, else what failed.
std::string saveMapFile(const TargetMap& map, const std::string& path);

/// What a service starts from.
struct MapStart {
  TargetMap map;            ///< the newest valid snapshot, or empty
  std::string loaded_from;  ///< its file; empty: none (no file yet, or none valid)
  /// One line per file that could not be loaded: why, and where it was set aside
  /// (`<file>.damaged-<now_s>`).
  std::vector<std::string> notes;
  /// One line per temporary file a writer killed mid-write left (`<file>.tmp.<pid>`), removed.
  std::vector<std::string> removed;
};

/// The newest valid snapshot of `path`: the file itself, else its previous snapshot. A file that does not
/// load (truncated, damaged, another format) is renamed aside, so the service starts and the next save
/// does not overwrite it. Temporary files of writers that died mid-write are removed.
MapStart loadMapForStart(const std::string& path, const PromotionRule& rule, std::int64_t now_s);

}  // namespace daisy::mapping
