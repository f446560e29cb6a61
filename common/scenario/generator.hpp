#pragma once
/// Random valid scenarios (`daisy scenario generate`): layouts nobody tuned daisy for, drawn from a seed.
/// The same seed gives the same file on every machine (the draws use a portable generator, not the
/// standard library's distributions).

#include <cstdint>
#include <optional>
#include <string>

#include "scenario/scenario.hpp"

namespace daisy::scenario {

enum class GeneratedKind {
  /// One robot, a forward and a reverse camera, one aisle of overhead tags from one surveyed tag; it
  /// drives to the end and comes back by reversing or by a U-turn.
  kAisle,
  /// One robot as kAisle, under an aisle of kLongAisleTargets tags with one surveyed tag (the first) and no
  /// gap: the chain at its longest, driven there and back (loop closure).
  kLongAisle,
  /// Two or three robots in two aisles, each aisle with its own surveyed tag; a later robot drives an
  /// aisle an earlier one calibrated.
  kFleet,
  /// A mothership's downward camera over a reference tag, with two or three commanded drones.
  kMothership,
};

constexpr int kLongAisleTargets = 30;

const char* toString(GeneratedKind kind);
/// "aisle", "long-aisle", "fleet", "mothership"; nullopt otherwise.
std::optional<GeneratedKind> generatedKindFromName(const std::string& name);

/// What is drawn (uniformly unless said):
/// - tags: side 0.15-0.4 m; heights 1.8-3.2 m above the floor with +-0.1 m from tag to tag; each tilted
///   up to 15 deg about a random horizontal axis and turned by any angle about its normal; spacing from
///   the cameras' footprint so that consecutive tags share a view; half of the aisles have a stretch of
///   2-3 missing tags, after which the next tag is surveyed;
/// - cameras: 640x480, 752x480 or 800x600, horizontal field of view 60-100 deg, principal point off
///   centre by up to 2 %, radial distortion k1 -0.25..0.05, k2 -0.05..0.1, tangential up to 1e-3;
///   mounted 0.3-0.8 m high, tilted 0-35 deg toward their side, turned any angle about the optical axis,
///   yawed up to 10 deg; rate 10, 15, 20 or 30 Hz;
/// - motion: 0.2-1.0 m/s per leg with a few cm of lateral and 1.5 deg of heading wobble; at the end of
///   the aisle a U-turn (in place or on a radius up to 0.3 m, 0.3-1.0 rad/s) or reversing;
/// - images: intensity noise 1-8 grey levels, blur 0-1.2 px; long aisles instead a real camera's
///   (vision/camera_effects.hpp): lens blur 0.3-0.8 px, defocus radius 0.5-1.5 px, vignetting 20-50 %,
///   uneven light ±10-30 %, shot noise at 1500-5000 electrons at white (an analog gain), read noise 1-3
///   grey levels, JPEG quality 70-92, motion blur over a 4-12 ms exposure;
/// - wheel odometry on half of the ground robots (drawn after the layout, which does not depend on it):
///   velocity σ 5-20 mm/s + 2-10 % of the speed, yaw rate σ 2-10 mrad/s + 2-10 % of the rate + 10-40
///   mrad per metre driven;
/// - mothership: height 5-8 m, every tag 0.5-0.9 m (the reference's and the drones' alike, as the UAV
///   paper has them), drones 1-2.5 m high 1-2.5 m off the reference, desired poses within 1.5 m of it,
///   tilt noise up to 1 deg.
/// Each layout is checked against its truth (the surveyed tag in the first view, tags large enough in
/// the image) and redrawn, from the same seed, until it holds.
/// Returns the scenario file's text (JSON, idl/scenario.proto), named "<kind>-<seed>".
std::string generateScenarioJson(GeneratedKind kind, std::uint64_t seed);

/// The same, parsed. Throws std::logic_error when the generated text does not load (a bug here).
Scenario generateScenario(GeneratedKind kind, std::uint64_t seed);

}  // namespace daisy::scenario
