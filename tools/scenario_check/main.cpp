// daisy-scenario-check FILE...: validates scenario files; prints one line per file, exits non-zero on
// the first invalid one with the message "<file>: <field path>: <problem>".
#include <cstdio>

#include "scenario/loader.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: daisy-scenario-check FILE...\n");
    return 2;
  }
  for (int i = 1; i < argc; ++i) {
    const daisy::scenario::ScenarioLoadResult result = daisy::scenario::loadScenario(argv[i]);
    if (!result.ok()) {
      std::fprintf(stderr, "%s\n", result.message().c_str());
      return 1;
    }
    std::printf("%s: ok (%zu targets, %zu vehicles)\n", argv[i], result.scenario->targets.size(),
                result.scenario->vehicles.size());
  }
  return 0;
}
