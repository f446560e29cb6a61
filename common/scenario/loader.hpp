#pragma once
/// Loading and validating scenario files (JSON, schema idl/scenario.proto).

#include <optional>
#include <string>

#include "scenario/scenario.hpp"

namespace daisy::scenario {

/// Outcome of loading a scenario: the scenario, or where and why it is wrong.
struct ScenarioLoadResult {
  std::optional<Scenario> scenario;
  /// File name (or the source name given to parseScenario).
  std::string file;
  /// Field path of the offending value, e.g. "vehicles[0].cameras[1].intrinsics.fx"; empty when the
  /// error is not about one field (unreadable file, JSON syntax).
  std::string field;
  /// What is wrong, e.g. "must be > 0".
  std::string problem;

  bool ok() const { return scenario.has_value(); }
  /// "<file>: <field>: <problem>" (or "<file>: <problem>" without a field); empty when ok.
  std::string message() const;
};

/// Reads and validates a scenario file. Checks every field: unknown fields, wrong JSON types,
/// missing required fields, non-unit quaternions (|q| - 1 beyond 1e-6), non-positive sizes and focal
/// lengths, non-increasing trajectory times, duplicate ids, cameras without intrinsics.
/// Never throws; failures are reported in the result.
ScenarioLoadResult loadScenario(const std::string& path);

/// As loadScenario, from JSON text; `source_name` stands for the file in messages.
ScenarioLoadResult parseScenario(const std::string& json_text, const std::string& source_name);

}  // namespace daisy::scenario
