// daisy: `daisy demo greenhouse|mothership`, `daisy watch`, `daisy topics`, `daisy echo TOPIC`, `daisy health SERVICE`,
// `daisy scenario generate`, `daisy map show|digest`, `daisy detect IMAGE...`
// (tools/daisy/*.hpp).
#include <cstdio>
#include <exception>
#include <iostream>
#include <limits.h>
#include <string>
#include <unistd.h>
#include <vector>

#include "command_line.hpp"
#include "demo.hpp"
#include "detect.hpp"
#include "generate.hpp"
#include "inspect.hpp"
#include "runtime/stop_signal.hpp"
#include "watch.hpp"

namespace {
std::string executableDir(const char* argv0) {
  char path[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", path, sizeof(path) - 1);
  std::string exe = n > 0 ? std::string(path, static_cast<std::size_t>(n)) : std::string(argv0);
  const auto slash = exe.rfind('/');
  return slash == std::string::npos ? "." : exe.substr(0, slash);
}
}  // namespace

int main(int argc, char** argv) {
  // First, before any thread exists: SIGINT/SIGTERM only request a stop (children get them unblocked).
  daisy::runtime::StopSignal stop;
  const std::vector<std::string> args(argv + 1, argv + argc);
  const auto parsed = daisy::tools::parseCommandLine(args, executableDir(argv[0]), DAISY_SCENARIO_DIR);
  std::cout << parsed.stdout_text;
  std::cerr << parsed.stderr_text;
  if (!parsed.command_line) return parsed.exit_code;
  try {
    switch (parsed.command_line->command) {
      case daisy::tools::Command::kDemo: return daisy::tools::runDemo(parsed.command_line->demo, stop);
      case daisy::tools::Command::kWatch: return daisy::tools::runWatch(parsed.command_line->watch, stop);
      case daisy::tools::Command::kTopics: return daisy::tools::runTopics(parsed.command_line->inspect, stop);
      case daisy::tools::Command::kEcho: return daisy::tools::runEcho(parsed.command_line->inspect, stop);
      case daisy::tools::Command::kHealth: return daisy::tools::runHealth(parsed.command_line->inspect, stop);
      case daisy::tools::Command::kMap:
        return daisy::tools::runMap(parsed.command_line->map, parsed.command_line->inspect, stop);
      case daisy::tools::Command::kGenerate:
        return daisy::tools::runGenerate(parsed.command_line->generate, std::cout, std::cerr);
      case daisy::tools::Command::kDetect:
        return daisy::tools::runDetect(parsed.command_line->detect, std::cout, std::cerr);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "daisy: %s\n", e.what());
    return 1;
  }
  return 1;
}
