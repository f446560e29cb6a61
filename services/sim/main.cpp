// daisy-sim: plays a scenario on the simulated clock and publishes its truth on daisy/sim/truth.
#include <cstdio>

#include "runtime/service.hpp"
#include "runtime/number_checks.hpp"
#include "sim/sim_node.hpp"

int main(int argc, char** argv) {
  daisy::runtime::Service service("sim", "Plays a scenario and publishes its ground truth (daisy/sim/truth).");
  service.leaveSharedMemoryOut();  // small samples only (runtime/service.hpp)
  daisy::sim::SimOptions options;
  auto& cli = service.cli();
  cli.add_option("--rate", options.rate, "simulated seconds per wall-clock second")
      ->check(daisy::runtime::finitePositive())
      ->capture_default_str();
  auto* epoch = cli.add_option("--epoch-ns", options.epoch_ns, "stamp of t = 0 in ns (default: now + 0.5 s)")
                    ->check(daisy::runtime::finitePositive());
  cli.add_option("--duration", options.duration_s, "simulated seconds to play (default: last waypoint time)")
      ->check(daisy::runtime::finiteNonNegative());
  cli.add_option("--on-end", options.on_end, "after the last tick: exit or wait")
      ->check(CLI::IsMember({"exit", "wait"}))
      ->capture_default_str();
  if (auto exit_code = service.parse(argc, argv)) return *exit_code;
  options.epoch_given = epoch->count() > 0;
  if (!service.scenario()) {
    std::fprintf(stderr, "daisy-sim: --scenario FILE is required\n");
    return 2;
  }
  return service.run([&](daisy::runtime::Service& s) { return daisy::sim::runSim(s, options); });
}
