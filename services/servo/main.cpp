// daisy-servo: turns each drone's regulation errors into a velocity command (2½-D visual servoing).
#include "runtime/service.hpp"
#include "runtime/number_checks.hpp"
#include "servo/servo_node.hpp"

int main(int argc, char** argv) {
  daisy::runtime::Service service("servo",
                                  "Turns each drone's errors (daisy/uav/error) into velocity commands (daisy/uav/command).");
  service.leaveSharedMemoryOut();  // small samples only (runtime/service.hpp)
  daisy::services::servo::ServoNodeOptions options;
  auto& cli = service.cli();
  cli.add_option("--lambda-v", options.gains.lambda_v, "translation gain (1/s)")->check(daisy::runtime::finitePositive())->capture_default_str();
  cli.add_option("--lambda-w", options.gains.lambda_w, "rotation gain (1/s)")->check(daisy::runtime::finitePositive())->capture_default_str();
  cli.add_option("--max-linear", options.gains.max_linear_mps, "speed limit (m/s)")->check(daisy::runtime::finitePositive())->capture_default_str();
  cli.add_option("--max-angular", options.gains.max_angular_radps, "turn rate limit (rad/s)")
      ->check(daisy::runtime::finitePositive())
      ->capture_default_str();
  cli.add_option("--hold-after", options.hold_after_s, "hold a drone whose errors stop for this long (s)")
      ->check(daisy::runtime::finitePositive())
      ->capture_default_str();
  if (auto exit_code = service.parse(argc, argv)) return *exit_code;
  return service.run([&](daisy::runtime::Service& s) { return daisy::services::servo::runServo(s, options); });
}
