// Fast DDS discovery server (fast-discovery-server from fastdds-tools) on loopback: two daisy
// participants with multicast off and no peers find each other only through the server.

#include <gtest/gtest.h>

#include <string>

#include "child_process.hpp"

namespace daisy::transport {
namespace {

using namespace std::chrono_literals;
using testing::ChildProcess;
using testing::TempDir;

constexpr std::uint32_t kDomain = 70;
const std::string kServer = "127.0.0.1:17170";

std::vector<std::string> peer(const char* role, int timeout_s) {
  return {DAISY_TRANSPORT_PEER, "--role", role, "--dds", "fastdds", "--domain", std::to_string(kDomain),
          "--scenario", "live", "--instances", "3", "--timeout-s", std::to_string(timeout_s), "--interface",
          "127.0.0.1", "--discovery-server", kServer};
}

TEST(DiscoveryServer, ClientsWithoutMulticastOrPeersMeetThroughTheServer) {
  TempDir dir;
  ChildProcess server({"/usr/bin/env", "fast-discovery-server", "-i", "0", "-l", "127.0.0.1", "-p", "17170"},
                      dir.path(), "server");
  ASSERT_TRUE(server.waitForOutput("Server is running", 10s)) << server.output() << server.errors();
  ChildProcess reader(peer("reader", 30), dir.path(), "reader");
  ChildProcess writer(peer("writer", 30), dir.path(), "writer");
  EXPECT_EQ(reader.wait(45s), 0) << reader.output() << reader.errors();
  EXPECT_EQ(writer.wait(15s), 0) << writer.output() << writer.errors();
  EXPECT_NE(reader.output().find("RESULT TargetEstimate ok"), std::string::npos) << reader.output();
  server.interrupt();  // fast-discovery-server removes its shared-memory segment only on SIGINT
  EXPECT_TRUE(server.wait(10s).has_value());
}

TEST(DiscoveryServer, WithoutTheServerTheClientsNeverMeet) {
  // The control: the same clients, no server. They must not find each other (so the test above
  // proves the server did the discovery, not multicast or a default peer).
  TempDir dir;
  ChildProcess reader(peer("reader", 4), dir.path(), "reader");
  ChildProcess writer(peer("writer", 4), dir.path(), "writer");
  EXPECT_NE(reader.wait(30s), 0) << reader.output();
  EXPECT_NE(writer.wait(30s), 0) << writer.output();
  EXPECT_NE(writer.output().find("TIMEOUT waiting for the reader"), std::string::npos) << writer.output();
}

}  // namespace
}  // namespace daisy::transport
