#include "command_line.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <unistd.h>

namespace daisy::tools {
namespace {

ParseOutcome parse(const std::vector<std::string>& args) { return parseCommandLine(args, "/opt/daisy/bin", "/src/deploy/scenarios"); }

TEST(CommandLine, DemoDefaults) {
  const ParseOutcome out = parse({"demo", "greenhouse"});
  ASSERT_TRUE(out.command_line) << out.stderr_text;
  const DemoOptions& demo = out.command_line->demo;
  EXPECT_EQ(out.command_line->command, Command::kDemo);
  EXPECT_EQ(demo.kind, "greenhouse");
  EXPECT_EQ(demo.scenario_path, "/src/deploy/scenarios/greenhouse-aisle.json");
  EXPECT_EQ(demo.bin_dir, "/opt/daisy/bin");
  EXPECT_EQ(demo.dds, "fastdds");
  EXPECT_EQ(demo.estimator, "rig");
  EXPECT_FALSE(demo.domain.has_value());
  EXPECT_FALSE(demo.duration_s.has_value());
  EXPECT_DOUBLE_EQ(demo.rate, 1.0);
}

TEST(CommandLine, DemoOptionsAreRead) {
  const ParseOutcome out = parse({"demo", "mothership", "--dds", "mixed", "--domain", "42", "--duration", "12.5",
                                  "--report", "r.json", "--estimator", "seed", "--rate", "2", "--bin-dir", "/tmp"});
  ASSERT_TRUE(out.command_line) << out.stderr_text;
  const DemoOptions& demo = out.command_line->demo;
  EXPECT_EQ(demo.scenario_path, "/src/deploy/scenarios/mothership.json");
  EXPECT_EQ(demo.dds, "mixed");
  EXPECT_EQ(*demo.domain, 42u);
  EXPECT_DOUBLE_EQ(*demo.duration_s, 12.5);
  EXPECT_EQ(demo.report_path, "r.json");
  EXPECT_EQ(demo.estimator, "seed");
  EXPECT_DOUBLE_EQ(demo.rate, 2.0);
  EXPECT_EQ(demo.bin_dir, "/tmp");
}

TEST(CommandLine, RejectsUnknownDemoKind) {
  const ParseOutcome out = parse({"demo", "orchard"});
  EXPECT_FALSE(out.command_line);
  EXPECT_EQ(out.exit_code, 2);
  EXPECT_EQ(out.stderr_text, "daisy: kind: orchard not in {greenhouse,mothership}\n");
}

TEST(CommandLine, RejectsBadDdsAndDomain) {
  ParseOutcome out = parse({"demo", "greenhouse", "--dds", "opendds"});
  EXPECT_EQ(out.exit_code, 2);
  EXPECT_EQ(out.stderr_text, "daisy: --dds: opendds not in {fastdds,cyclonedds,mixed}\n");
  out = parse({"demo", "greenhouse", "--domain", "233"});
  EXPECT_EQ(out.exit_code, 2);
  EXPECT_EQ(out.stderr_text, "daisy: --domain: Value 233 not in range 0 to 232\n");
  out = parse({"demo", "greenhouse", "--rate", "0"});
  EXPECT_EQ(out.exit_code, 2);
  EXPECT_NE(out.stderr_text.find("--rate"), std::string::npos) << out.stderr_text;
}

TEST(CommandLine, RejectsMissingScenarioFile) {
  const ParseOutcome out = parse({"demo", "greenhouse", "--scenario", "/no/such/file.json"});
  EXPECT_EQ(out.exit_code, 2);
  EXPECT_EQ(out.stderr_text, "daisy: --scenario: File does not exist: /no/such/file.json\n");
}

TEST(CommandLine, NeedsACommand) {
  const ParseOutcome out = parse({});
  EXPECT_EQ(out.exit_code, 2);
  EXPECT_EQ(out.stderr_text.rfind("daisy: ", 0), 0u);
}

TEST(CommandLine, HelpGoesToStdoutWithExitZero) {
  const ParseOutcome out = parse({"demo", "--help"});
  EXPECT_FALSE(out.command_line);
  EXPECT_EQ(out.exit_code, 0);
  EXPECT_NE(out.stdout_text.find("--estimator"), std::string::npos);
}

TEST(CommandLine, TopicsAndEcho) {
  ParseOutcome out = parse({"topics", "--domain", "7", "--seconds", "1.5", "--loopback", "--dds", "cyclonedds"});
  ASSERT_TRUE(out.command_line) << out.stderr_text;
  EXPECT_EQ(out.command_line->command, Command::kTopics);
  EXPECT_EQ(out.command_line->inspect.domain, 7u);
  EXPECT_DOUBLE_EQ(out.command_line->inspect.seconds, 1.5);
  EXPECT_TRUE(out.command_line->inspect.network.loopback);
  EXPECT_EQ(out.command_line->inspect.dds, "cyclonedds");
  out = parse({"echo", "daisy/camera/wmr1-fwd/image", "--count", "3"});
  ASSERT_TRUE(out.command_line) << out.stderr_text;
  EXPECT_EQ(out.command_line->command, Command::kEcho);
  EXPECT_EQ(out.command_line->inspect.topic, "daisy/camera/wmr1-fwd/image");
  EXPECT_EQ(out.command_line->inspect.count, 3u);
}

TEST(CommandLine, HealthNamesAServiceAndWaitsTenSecondsAtMost) {
  ParseOutcome out = parse({"health", "fusion/wmr1", "--domain", "7", "--loopback"});
  ASSERT_TRUE(out.command_line) << out.stderr_text;
  EXPECT_EQ(out.command_line->command, Command::kHealth);
  EXPECT_EQ(out.command_line->inspect.service, "fusion/wmr1");
  EXPECT_EQ(out.command_line->inspect.domain, 7u);
  EXPECT_DOUBLE_EQ(out.command_line->inspect.timeout_s, 10.0);
  EXPECT_DOUBLE_EQ(out.command_line->inspect.window_s, 2.0);
  out = parse({"health", "sim", "--timeout", "3", "--window", "0.5"});
  ASSERT_TRUE(out.command_line) << out.stderr_text;
  EXPECT_DOUBLE_EQ(out.command_line->inspect.timeout_s, 3.0);
  EXPECT_DOUBLE_EQ(out.command_line->inspect.window_s, 0.5);
  EXPECT_EQ(parse({"health"}).exit_code, 2);
  EXPECT_EQ(parse({"health", "sim", "--window", "nan"}).exit_code, 2);
}

TEST(CommandLine, WatchAndTheNetworkFile) {
  const std::string file = ::testing::TempDir() + "/daisy_watch_network.toml";
  std::ofstream(file) << "no-multicast = true\npeer = [\"10.0.0.7\"]\nno-shared-memory = true\n";
  auto out = parse({"watch", "--domain", "9", "--config", file, "--duration", "3", "--report", "r.json"});
  ASSERT_TRUE(out.command_line) << out.stderr_text;
  EXPECT_EQ(out.command_line->command, Command::kWatch);
  const WatchOptions& watch = out.command_line->watch;
  EXPECT_EQ(watch.join.domain, 9u);
  EXPECT_EQ(*watch.duration_s, 3.0);
  EXPECT_EQ(watch.report_path, "r.json");
  EXPECT_TRUE(watch.join.network.no_multicast);
  EXPECT_TRUE(watch.join.network.no_shared_memory);
  EXPECT_EQ(watch.join.network.peers, std::vector<std::string>{"10.0.0.7"});
  // An option given on the command line wins over the file.
  out = parse({"health", "fusion/wmr1", "--config", file, "--peer", "10.0.0.8"});
  ASSERT_TRUE(out.command_line) << out.stderr_text;
  EXPECT_EQ(out.command_line->inspect.network.peers, std::vector<std::string>{"10.0.0.8"});
  EXPECT_TRUE(out.command_line->inspect.network.no_multicast);
  // A key that is not a network option is named.
  std::ofstream(file) << "camera = \"x\"\n";
  out = parse({"topics", "--config", file});
  EXPECT_FALSE(out.command_line);
  EXPECT_EQ(out.exit_code, 2);
  EXPECT_NE(out.stderr_text.find("camera"), std::string::npos) << out.stderr_text;
  std::remove(file.c_str());
}

TEST(CommandLine, ScenarioGenerateNeedsASeedAndAFile) {
  ParseOutcome out = parse({"scenario", "generate", "--seed", "42", "--kind", "fleet", "-o", "fleet.json"});
  ASSERT_TRUE(out.command_line) << out.stderr_text;
  EXPECT_EQ(out.command_line->command, Command::kGenerate);
  EXPECT_EQ(out.command_line->generate.seed, 42u);
  EXPECT_EQ(out.command_line->generate.kind, "fleet");
  EXPECT_EQ(out.command_line->generate.output_path, "fleet.json");
  out = parse({"scenario", "generate", "--seed", "1", "-o", "-"});
  ASSERT_TRUE(out.command_line) << out.stderr_text;
  EXPECT_EQ(out.command_line->generate.kind, "aisle");
  EXPECT_EQ(parse({"scenario", "generate", "-o", "a.json"}).exit_code, 2);
  EXPECT_EQ(parse({"scenario", "generate", "--seed", "1"}).exit_code, 2);
  EXPECT_EQ(parse({"scenario", "generate", "--seed", "-3", "-o", "a.json"}).exit_code, 2);
  EXPECT_EQ(parse({"scenario", "generate", "--seed", "1", "--kind", "orchard", "-o", "a.json"}).exit_code, 2);
  EXPECT_EQ(parse({"scenario"}).exit_code, 2);
}

TEST(CommandLine, EchoRejectsUnknownTopic) {
  const ParseOutcome out = parse({"echo", "daisy/poses"});
  EXPECT_EQ(out.exit_code, 2);
  EXPECT_EQ(out.stderr_text.rfind("daisy: echo: unknown topic daisy/poses (", 0), 0u) << out.stderr_text;
}

TEST(CommandLine, TopicTypes) {
  EXPECT_EQ(messageTypeOfTopic("daisy/vehicle/pose"), "VehiclePose");
  EXPECT_EQ(messageTypeOfTopic("daisy/heartbeat"), "Heartbeat");
  EXPECT_EQ(messageTypeOfTopic("daisy/camera/wmr1-fwd/image"), "Image");
  EXPECT_EQ(messageTypeOfTopic("daisy/camera//image"), "");
  EXPECT_EQ(messageTypeOfTopic("daisy/camera/a/b/image"), "");
  EXPECT_EQ(messageTypeOfTopic("daisy/camera/info"), "CameraInfo");
}

TEST(CommandLine, MapShowAndDigest) {
  ParseOutcome out = parse({"map", "digest", "--domain", "7", "--seconds", "0.5"});
  ASSERT_TRUE(out.command_line) << out.stderr_text;
  EXPECT_EQ(out.command_line->command, Command::kMap);
  EXPECT_TRUE(out.command_line->map.digest_only);
  EXPECT_TRUE(out.command_line->map.file.empty());
  EXPECT_DOUBLE_EQ(out.command_line->map.seconds, 0.5);
  EXPECT_EQ(out.command_line->inspect.domain, 7u);
  char path[] = "/tmp/daisy-map-cli-XXXXXX";
  const int fd = mkstemp(path);
  ASSERT_GE(fd, 0);
  out = parse({"map", "show", path});
  ::remove(path);
  ASSERT_TRUE(out.command_line) << out.stderr_text;
  EXPECT_FALSE(out.command_line->map.digest_only);
  EXPECT_EQ(out.command_line->map.file, path);
  out = parse({"map"});
  EXPECT_EQ(out.exit_code, 2);
  EXPECT_NE(out.stderr_text.find("daisy: "), std::string::npos);
  out = parse({"map", "show", "/nonexistent/map.json"});
  EXPECT_EQ(out.exit_code, 2);
  EXPECT_NE(out.stderr_text.find("/nonexistent/map.json"), std::string::npos);
  out = parse({"map", "digest", "--seconds", "0"});
  EXPECT_EQ(out.exit_code, 2);
}

}  // namespace
}  // namespace daisy::tools
