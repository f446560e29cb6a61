#pragma once
/// `daisy scenario generate`: writes a random valid scenario (scenario/generator.hpp).

#include <ostream>

#include "command_line.hpp"

namespace daisy::tools {

/// Writes the scenario of `options` (atomically, or to `out` for "-") and one line on `out` saying what it
/// holds; problems as one line on `err`. Returns the exit code.
int runGenerate(const GenerateOptions& options, std::ostream& out, std::ostream& err);

}  // namespace daisy::tools
