#include "scenario/scenario.hpp"

namespace daisy::scenario {
namespace {

struct ColourEntry {
  Colour colour;
  const char* name;
  std::array<std::uint8_t, 3> rgb;
};

// Saturated print colours, far apart in hue so a segmenter can tell them apart.
constexpr ColourEntry kColours[] = {
    {Colour::kRed, "red", {200, 30, 30}},        {Colour::kGreen, "green", {30, 170, 50}},
    {Colour::kBlue, "blue", {30, 60, 200}},      {Colour::kYellow, "yellow", {230, 210, 30}},
    {Colour::kCyan, "cyan", {30, 190, 210}},     {Colour::kMagenta, "magenta", {200, 40, 180}},
    {Colour::kOrange, "orange", {240, 130, 20}},
};

}  // namespace

const char* colourName(Colour colour) {
  for (const auto& entry : kColours)
    if (entry.colour == colour) return entry.name;
  return "unknown";
}

std::optional<Colour> colourFromName(const std::string& name) {
  for (const auto& entry : kColours)
    if (name == entry.name) return entry.colour;
  return std::nullopt;
}

std::optional<CameraEffects::Demosaicing> demosaicingFromName(const std::string& name) {
  using Demosaicing = CameraEffects::Demosaicing;
  if (name == "none") return Demosaicing::kNone;
  if (name == "bilinear") return Demosaicing::kBilinear;
  if (name == "edge_aware") return Demosaicing::kEdgeAware;
  return std::nullopt;
}

std::array<std::uint8_t, 3> colourRgb(Colour colour) {
  for (const auto& entry : kColours)
    if (entry.colour == colour) return entry.rgb;
  return {0, 0, 0};
}

}  // namespace daisy::scenario
