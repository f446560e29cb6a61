#include "generate.hpp"

#include <algorithm>
#include <exception>

#include "runtime/atomic_file.hpp"
#include "scenario/generator.hpp"
#include "scenario/loader.hpp"

namespace daisy::tools {

int runGenerate(const GenerateOptions& options, std::ostream& out, std::ostream& err) {
  const auto kind = scenario::generatedKindFromName(options.kind);
  if (!kind) {
    err << "daisy: scenario generate: --kind " << options.kind << " is not aisle, fleet or mothership\n";
    return 2;
  }
  std::string text;
  try {
    text = scenario::generateScenarioJson(*kind, options.seed);
  } catch (const std::exception& e) {
    err << "daisy: scenario generate: " << e.what() << "\n";
    return 1;
  }
  if (options.output_path == "-") {
    out << text;
    return 0;
  }
  if (const auto failure = runtime::writeFileAtomically(options.output_path, text); !failure.empty()) {
    err << "daisy: scenario generate: " << failure << "\n";
    return 1;
  }
  const auto s = *scenario::parseScenario(text, options.output_path).scenario;
  double end_s = 0;
  for (const auto& v : s.vehicles) end_s = std::max(end_s, v.trajectory.back().t_s);
  out << "wrote " << options.output_path << ": " << s.name << ", " << s.targets.size() << " targets, "
      << s.vehicles.size() << " vehicles, " << end_s << " s\n";
  return 0;
}

}  // namespace daisy::tools
