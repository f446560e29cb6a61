#pragma once
/// Stable 64-bit ids for DDS keys (DESIGN.md: two uint64 keys per keyed type, names as fields).
/// Every process derives the same id from the same name, so no registry is needed.

#include <cstdint>
#include <string_view>

namespace daisy::runtime {

/// FNV-1a 64 of `name`: the id of a vehicle, camera, service or simulator entity.
std::uint64_t stableId(std::string_view name);

/// The id of a detected target from what a detector reads off it: family ("apriltag36h11" or
/// "colour") in the high 32 bits, code (tag code or colour index) in the low 32. Detector and map
/// agree without a site file. Unknown families hash their name into the high bits.
std::uint64_t targetKey(std::string_view family, std::uint32_t code);

inline constexpr std::string_view kAprilTagFamily = "apriltag36h11";
inline constexpr std::string_view kColourFamily = "colour";

}  // namespace daisy::runtime
