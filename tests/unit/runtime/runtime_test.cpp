#include <gtest/gtest.h>
#include <signal.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "runtime/health.hpp"
#include "runtime/ids.hpp"
#include "runtime/number_checks.hpp"
#include "runtime/service.hpp"
#include "runtime/stop_signal.hpp"
#include "runtime/stream_clock.hpp"

namespace daisy::runtime {
namespace {

TEST(Ids, StableAndDistinct) {
  EXPECT_EQ(stableId("wmr1-fwd"), stableId("wmr1-fwd"));
  EXPECT_NE(stableId("wmr1-fwd"), stableId("wmr1-rev"));
  EXPECT_EQ(stableId(""), 0xcbf29ce484222325ULL);  // FNV-1a offset basis
  EXPECT_EQ(stableId("a"), 0xaf63dc4c8601ec8cULL);  // published FNV-1a 64 test vector
  std::set<std::uint64_t> keys;
  for (std::uint32_t code = 0; code < 587; ++code) keys.insert(targetKey(kAprilTagFamily, code));
  for (std::uint32_t colour = 0; colour < 7; ++colour) keys.insert(targetKey(kColourFamily, colour));
  EXPECT_EQ(keys.size(), 587u + 7u);
  EXPECT_EQ(targetKey(kAprilTagFamily, 5) >> 32, 1u);
  EXPECT_EQ(targetKey("other", 5) >> 32 & 0x80000000u, 0x80000000u);
}

TEST(StreamClock, NewerIsTakenOlderIsStaleAndAJumpBackIsARestart) {
  runtime::StreamClock clock(1'000'000'000);
  EXPECT_EQ(clock.admit(5'000'000'000), runtime::StampOrder::kNewer);
  EXPECT_EQ(clock.admit(5'000'000'000), runtime::StampOrder::kStale);  // a duplicate
  EXPECT_EQ(clock.admit(4'100'000'000), runtime::StampOrder::kStale);  // 0.9 s back
  EXPECT_EQ(clock.last(), 5'000'000'000);
  EXPECT_EQ(clock.admit(5'000'000'001), runtime::StampOrder::kNewer);
  EXPECT_EQ(clock.admit(1'000'000), runtime::StampOrder::kRestarted);  // the source began again
  EXPECT_EQ(clock.last(), 1'000'000);
  EXPECT_EQ(clock.admit(2'000'000), runtime::StampOrder::kNewer);  // its new clock is followed
  EXPECT_STREQ(runtime::toString(runtime::StampOrder::kStale), "stale");
}

TEST(NumberChecks, RefuseWhatIsNotAFiniteNumberInBounds) {
  const auto check = [&](const CLI::Validator& c, std::string value) { return c(value); };
  EXPECT_EQ(check(runtime::finitePositive(), "2.5"), "");
  for (const char* bad : {"nan", "inf", "-1", "0", "", "3m", "1e400"})
    EXPECT_NE(check(runtime::finitePositive(), bad), "") << bad;
  EXPECT_EQ(check(runtime::finiteNonNegative(), "0"), "");
  EXPECT_NE(check(runtime::finiteNonNegative(), "-0.1"), "");
  EXPECT_NE(check(runtime::finiteNonNegative(), "nan"), "");
  EXPECT_EQ(check(runtime::finiteRange(0.05, 60.0), "60"), "");
  for (const char* bad : {"nan", "0.01", "60.5", "-inf"})
    EXPECT_NE(check(runtime::finiteRange(0.05, 60.0), bad), "") << bad;
}

TEST(Health, CountsAndSources) {
  Health health;
  health.count("processed.frames", 3);
  health.drop("malformed_image");
  health.drop("malformed_image");
  health.addSource([] { return std::vector<msg::Counter>{{"dropped.images.non_finite", 4}}; });
  EXPECT_EQ(health.value("processed.frames"), 3u);
  EXPECT_EQ(health.value("dropped.malformed_image"), 2u);
  const auto snapshot = health.snapshot();
  ASSERT_EQ(snapshot.size(), 3u);
  EXPECT_EQ(snapshot[0].name, "dropped.images.non_finite");
  EXPECT_EQ(snapshot[0].value, 4u);
  EXPECT_EQ(snapshot[1].name, "dropped.malformed_image");
  EXPECT_EQ(snapshot[2].name, "processed.frames");
  for (int i = 0; i < 100; ++i) health.count("c" + std::to_string(i));
  EXPECT_EQ(health.snapshot().size(), 64u);  // the IDL bound
}

std::optional<int> parseArgs(Service& service, std::vector<std::string> args) {
  args.insert(args.begin(), "daisy-test");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return service.parse(static_cast<int>(argv.size()), argv.data());
}

TEST(Service, ParsesCommonOptionsAndConfigFile) {
  const auto dir = std::filesystem::temp_directory_path() / ("daisy_runtime_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const auto config = dir / "feature.toml";
  std::ofstream(config) << "domain = 17\ncamera = \"wmr1-fwd\"\nloopback = true\n";
  Service service("feature", "test");
  std::string camera;
  service.cli().add_option("--camera", camera)->required();
  service.nameInstanceBy(camera);
  EXPECT_EQ(parseArgs(service, {"--config", config.string(), "--dds", "cyclonedds"}), std::nullopt);
  EXPECT_EQ(camera, "wmr1-fwd");
  EXPECT_EQ(service.options().domain, 17u);
  const auto p = service.participantOptions();
  EXPECT_EQ(p.domain_id, 17u);
  EXPECT_EQ(p.backend, transport::Backend::kCycloneDds);
  EXPECT_FALSE(p.multicast);
  EXPECT_EQ(service.instanceName(), "feature-wmr1-fwd");
  std::filesystem::remove_all(dir);
}

// What compose files give every container: DAISY_* defaults, a mounted network file; the command line
// still comes first, then the --config files, then the environment.
TEST(Service, EnvironmentAndNetworkFilesGiveDefaults) {
  const auto dir = std::filesystem::temp_directory_path() / ("daisy_runtime_env_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const auto network = dir / "network.toml";
  std::ofstream(network) << "no-shared-memory = true\nno-multicast = true\npeer = [\"127.0.0.1\", \"localhost\"]\n";
  const auto service_file = dir / "service.toml";
  std::ofstream(service_file) << "heartbeat-period = 0.5\n";
  ::setenv("DAISY_DOMAIN", "23", 1);
  ::setenv("DAISY_CONFIG", network.c_str(), 1);
  {
    Service service("env", "test");
    EXPECT_EQ(parseArgs(service, {"--config", service_file.string()}), std::nullopt);
    const auto p = service.participantOptions();
    EXPECT_EQ(p.domain_id, 23u);
    EXPECT_DOUBLE_EQ(service.options().heartbeat_period_s, 0.5);
    EXPECT_TRUE(p.shared_memory);  // --config replaces DAISY_CONFIG: env3 gives both files
  }
  {
    Service service("env2", "test");
    EXPECT_EQ(parseArgs(service, {"--domain", "5"}), std::nullopt);
    const auto p = service.participantOptions();
    EXPECT_EQ(p.domain_id, 5u);  // the command line wins over DAISY_DOMAIN
    EXPECT_FALSE(p.shared_memory);
    EXPECT_FALSE(p.multicast);
    EXPECT_EQ(p.peers, (std::vector<std::string>{"127.0.0.1", "127.0.0.1"}));  // localhost resolved
  }
  {
    Service service("env3", "test");
    EXPECT_EQ(parseArgs(service, {"--config", network.string(), "--config", service_file.string()}), std::nullopt);
    EXPECT_FALSE(service.participantOptions().shared_memory);
    EXPECT_DOUBLE_EQ(service.options().heartbeat_period_s, 0.5);
  }
  ::setenv("DAISY_CONFIG", (dir / "missing.toml").c_str(), 1);
  {
    Service service("env4", "test");
    testing::internal::CaptureStderr();
    EXPECT_EQ(parseArgs(service, {}), 2);
    EXPECT_NE(testing::internal::GetCapturedStderr().find("DAISY_CONFIG"), std::string::npos);
  }
  ::unsetenv("DAISY_CONFIG");
  {
    Service service("env5", "test");
    testing::internal::CaptureStderr();
    EXPECT_EQ(parseArgs(service, {"--peer", "no-such-host.invalid"}), 2);
    EXPECT_NE(testing::internal::GetCapturedStderr().find("no-such-host.invalid"), std::string::npos);
  }
  ::unsetenv("DAISY_DOMAIN");
  std::filesystem::remove_all(dir);
}

TEST(Service, BadInputEndsWithExitCode2) {
  const auto dir = std::filesystem::temp_directory_path() / ("daisy_runtime_bad_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  {
    Service service("a", "test");
    EXPECT_EQ(parseArgs(service, {"--domain", "400"}), 2);
  }
  {
    Service service("b", "test");
    EXPECT_EQ(parseArgs(service, {"--no-such-option"}), 2);
  }
  {
    const auto config = dir / "extra.toml";
    std::ofstream(config) << "domian = 3\n";
    Service service("c", "test");
    EXPECT_EQ(parseArgs(service, {"--config", config.string()}), 2);
  }
  {
    const auto bad = dir / "bad.json";
    std::ofstream(bad) << "{\"name\": 3}";
    Service service("d", "test");
    testing::internal::CaptureStderr();
    EXPECT_EQ(parseArgs(service, {"--scenario", bad.string()}), 2);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_NE(err.find("daisy-d: "), std::string::npos) << err;
    EXPECT_NE(err.find("bad.json"), std::string::npos) << err;
  }
  // NaN and infinity are not numbers an option can mean, on the command line or in a config file.
  for (const char* value : {"nan", "NaN", "inf", "-inf", "1e400", "0.01", "61"}) {
    Service service("f", "test");
    testing::internal::CaptureStderr();
    EXPECT_EQ(parseArgs(service, {"--heartbeat-period", value}), 2) << value;
    testing::internal::GetCapturedStderr();
  }
  {
    const auto config = dir / "nan.toml";
    std::ofstream(config) << "heartbeat-period = nan\n";
    Service service("g", "test");
    testing::internal::CaptureStderr();
    EXPECT_EQ(parseArgs(service, {"--config", config.string()}), 2);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_NE(err.find("finite"), std::string::npos) << err;
  }
  {
    Service service("h", "test");
    EXPECT_EQ(parseArgs(service, {"--heartbeat-period", "0.5"}), std::nullopt);
    EXPECT_DOUBLE_EQ(service.options().heartbeat_period_s, 0.5);
  }
  {
    Service service("e", "test");
    testing::internal::CaptureStdout();
    EXPECT_EQ(parseArgs(service, {"--help"}), 0);
    EXPECT_NE(testing::internal::GetCapturedStdout().find("--domain"), std::string::npos);
  }
  std::filesystem::remove_all(dir);
}

TEST(StopSignal, SigtermRequestsStop) {
  StopSignal stop;
  EXPECT_FALSE(stop.waitFor(std::chrono::milliseconds(10)));
  kill(getpid(), SIGTERM);
  EXPECT_TRUE(stop.waitFor(std::chrono::seconds(1)));
  EXPECT_EQ(stop.signalNumber(), SIGTERM);
}

}  // namespace
}  // namespace daisy::runtime

