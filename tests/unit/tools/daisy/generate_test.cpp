#include "generate.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <unistd.h>

#include "scenario/loader.hpp"

namespace daisy::tools {
namespace {

TEST(Generate, WritesAScenarioThatLoadsAndSaysWhatItHolds) {
  const auto dir = std::filesystem::temp_directory_path() / ("daisy-generate-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "aisle.json").string();
  std::ostringstream out, err;
  EXPECT_EQ(runGenerate({"aisle", 3, path}, out, err), 0) << err.str();
  EXPECT_NE(out.str().find("wrote " + path + ": aisle-3, "), std::string::npos) << out.str();
  const auto loaded = scenario::loadScenario(path);
  EXPECT_TRUE(loaded.ok()) << loaded.message();
  std::ostringstream text, err2;
  EXPECT_EQ(runGenerate({"aisle", 3, "-"}, text, err2), 0);
  EXPECT_EQ(scenario::parseScenario(text.str(), "-").scenario->targets.size(), loaded.scenario->targets.size());
  std::ostringstream out3, err3;
  EXPECT_EQ(runGenerate({"aisle", 3, (dir / "missing" / "a.json").string()}, out3, err3), 1);
  EXPECT_NE(err3.str().find("daisy: scenario generate: "), std::string::npos) << err3.str();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace daisy::tools
