#pragma once
/// Persistence of a vehicle's target map as JSON, written atomically (temp file in the same folder,
/// fsync, rename, fsync of the folder), so a kill -9 at any moment leaves either the old or the new
/// file, never a torn one.
///
/// Format (one object): {"format": "daisy-target-map/1", "targets": [{"id": <uint64>, "name": ...,
/// "family": ..., "code": N, "width_m": ..., "height_m": ..., "status": "surveyed|chained|calibrated|unknown",
/// "position": [x, y, z], "quaternion_wxyz": [w, x, y, z], "covariance": [36, row-major, (δt, δθ) in G],
/// "information": [36], "common_covariance": [36], "observations": N, "revision": N, "depth": N,
/// "stamp_ns": N}]}. Doubles are written with round-trip precision.

#include <string>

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

/// Writes `map` to `path` atomically. Returns an empty string on success, else what failed.
std::string saveMapFile(const TargetMap& map, const std::string& path);

}  // namespace daisy::mapping
