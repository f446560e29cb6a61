#pragma once
/// `daisy map show|digest`: the fleet's fused map (mapping/fused_map.hpp) as text, built from the records of
/// daisy/map/targets (inspect.cpp joins the domain) or from a vehicle's map file. DDS-free.

#include <cstdint>
#include <map>
#include <string>

#include "mapping/fused_map.hpp"

namespace daisy::tools {

/// A fused map and the names of its targets (as the records or the file give them).
struct NamedFusedMap {
  mapping::FusedMap map;
  std::map<std::uint64_t, std::string> names;
  std::size_t refused = 0;  ///< records the fused map did not store (invalid)
};

/// The map file at `path` (mapping/map_file.hpp) as records of one source (id 0: the file's vehicle).
/// ok = false with the reason in `error` when the file does not load.
struct MapFileView {
  bool ok = false;
  std::string error;
  NamedFusedMap fused;
};
MapFileView fusedMapFromFile(const std::string& path);

/// One line: "<digest> <N> targets, <R> records, <C> in conflict".
std::string formatDigest(const mapping::FusedMap& map);
/// The digest line, then one line per target (status, position, σ, what was made of its records), then
/// every record in conflict with the source and how far it is from the fused estimate.
std::string formatFusedMap(const NamedFusedMap& fused);

}  // namespace daisy::tools
