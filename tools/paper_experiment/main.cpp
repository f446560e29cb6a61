// daisy-paper-experiment: reproduces the greenhouse paper's experiment (section 4) and prints the table.
#include <cstdio>

#include "greenhouse_experiment.hpp"

int main() {
  const daisy::paper::ExperimentResult result = daisy::paper::runGreenhouseExperiment();
  std::fputs(daisy::paper::formatExperiment(result).c_str(), stdout);
  for (const auto& c : result.cases)
    if (!c.ok) return 1;
  return 0;
}
