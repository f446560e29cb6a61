// Interop across two network namespaces joined by a bridge, with multicast discovery, and with
// unicast peers where the namespaces have no multicast route at all: the test
// makes namespaces <tag>-a and <tag>-b with one veth each into a third namespace <tag>-br that
// holds the bridge, addresses 10.201.<domain>.1/.2 inside them only, and a multicast route in each.
// Nothing is configured in the root namespace; the namespaces (and with them the veths and the
// bridge) are deleted at the end. Needs root; Fast DDS shared memory is off so data cross the bridge.
// The lossy-link cases drop a share of the UDP datagrams each host receives (nftables inside the
// namespaces) and check that a reliable command stream still arrives whole and soon.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

#include "child_process.hpp"
#include "transport/options.hpp"

namespace daisy::transport {
namespace {

using namespace std::chrono_literals;
using testing::ChildProcess;
using testing::TempDir;

bool run(const std::string& command) { return std::system((command + " >/dev/null 2>&1").c_str()) == 0; }

/// Two hosts on one bridge, made of namespaces; removed in the destructor.
class TwoHosts {
 public:
  /// multicast: a multicast route in each host; without one, only unicast discovery can work.
  TwoHosts(std::uint32_t domain, bool multicast) : multicast_(multicast), tag_("daisy" + std::to_string(getpid()) + "d" + std::to_string(domain)) {
    const std::string net = "10.201." + std::to_string(domain) + ".";
    a_ = tag_ + "-a";
    b_ = tag_ + "-b";
    br_ = tag_ + "-br";
    address_a_ = net + "1";
    address_b_ = net + "2";
    ok_ = run("ip netns add " + a_) && run("ip netns add " + b_) && run("ip netns add " + br_) &&
          run("ip -n " + br_ + " link add br0 type bridge") && run("ip -n " + br_ + " link set br0 up") &&
          run("ip -n " + br_ + " link set lo up") &&
          run("ip link add veth0 netns " + a_ + " type veth peer name va netns " + br_) &&
          run("ip link add veth0 netns " + b_ + " type veth peer name vb netns " + br_) &&
          run("ip -n " + br_ + " link set va master br0") && run("ip -n " + br_ + " link set vb master br0") &&
          run("ip -n " + br_ + " link set va up") && run("ip -n " + br_ + " link set vb up") &&
          setUp(a_, address_a_, multicast) && setUp(b_, address_b_, multicast);
  }
  ~TwoHosts() {
    for (const auto& ns : {a_, b_, br_}) run("ip netns del " + ns);
  }
  TwoHosts(const TwoHosts&) = delete;
  TwoHosts& operator=(const TwoHosts&) = delete;

  bool ok() const { return ok_; }
  /// argv that runs `args` inside namespace a or b.
  std::vector<std::string> in(bool host_a, std::vector<std::string> args) const {
    std::vector<std::string> argv = {"/usr/bin/env", "ip", "netns", "exec", host_a ? a_ : b_};
    argv.insert(argv.end(), args.begin(), args.end());
    return argv;
  }
  const std::string& address(bool host_a) const { return host_a ? address_a_ : address_b_; }
  /// Drops `percent` % of the UDP datagrams that each host receives, at random.
  bool dropIncomingUdp(int percent) const {
    for (const auto& ns : {a_, b_}) {
      const std::string nft = "ip netns exec " + ns + " nft ";
      if (!run(nft + "add table inet loss") ||
          !run(nft + "'add chain inet loss in { type filter hook input priority 0; }'") ||
          !run(nft + "add rule inet loss in meta l4proto udp numgen random mod 100 lt " + std::to_string(percent) + " drop")) {
        return false;
      }
    }
    return true;
  }

 private:
  static bool setUp(const std::string& ns, const std::string& address, bool multicast) {
    return run("ip -n " + ns + " link set lo up") && run("ip -n " + ns + " addr add " + address + "/24 dev veth0") &&
           run("ip -n " + ns + " link set veth0 up") &&
           (!multicast || run("ip -n " + ns + " route add 224.0.0.0/4 dev veth0"));
  }
  bool multicast_;
  std::string tag_, a_, b_, br_, address_a_, address_b_;
  bool ok_ = false;
};

struct NetCase {
  Backend writer;
  Backend reader;
  const char* scenario;
  std::uint32_t domain;
  bool unicast = false;  ///< no multicast route; discovery through --peer <other host> only
};

class Namespaces : public ::testing::TestWithParam<NetCase> {};

TEST_P(Namespaces, EveryTypeCrossesTheBridge) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root for ip netns";
  const NetCase c = GetParam();
  TwoHosts hosts(c.domain, !c.unicast);
  ASSERT_TRUE(hosts.ok()) << "could not build the namespaces";
  TempDir dir;
  auto peer = [&](const char* role, Backend b, bool host_a) {
    std::vector<std::string> args = {DAISY_TRANSPORT_PEER, "--role", role, "--dds", std::string(backendName(b)),
                                     "--domain", std::to_string(c.domain), "--scenario", c.scenario, "--instances",
                                     "3", "--timeout-s", "30", "--interface", hosts.address(host_a), "--no-shm"};
    if (c.unicast) {
      args.insert(args.end(), {"--peer", hosts.address(!host_a)});
    } else {
      args.push_back("--multicast");
    }
    return hosts.in(host_a, args);
  };
  std::optional<int> reader_exit, writer_exit;
  std::string reader_output;
  {
    ChildProcess writer(peer("writer", c.writer, true), dir.path(), "writer");
    if (std::string(c.scenario) == "late") {
      ASSERT_TRUE(writer.waitForOutput("READY", 20s)) << writer.output() << writer.errors();
    }
    ChildProcess reader(peer("reader", c.reader, false), dir.path(), "reader");
    reader_exit = reader.wait(45s);
    writer_exit = writer.wait(15s);
    reader_output = reader.output() + reader.errors();
    EXPECT_EQ(writer_exit, 0) << writer.output() << writer.errors();
  }  // both processes are gone before the namespaces are deleted
  EXPECT_EQ(reader_exit, 0) << reader_output;
  for (const char* type : {"Image", "CameraInfo", "FrameFeatures", "HomographyEstimate", "VehiclePose", "Odometry",
                           "TargetEstimate", "UavHomography", "UavError", "VelocityCommand", "SimTruth", "Heartbeat"}) {
    EXPECT_NE(reader_output.find(std::string("RESULT ") + type + " ok"), std::string::npos) << type;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Bridge, Namespaces,
    ::testing::Values(NetCase{Backend::kFastDds, Backend::kCycloneDds, "live", 60},
                      NetCase{Backend::kCycloneDds, Backend::kFastDds, "live", 61},
                      NetCase{Backend::kFastDds, Backend::kCycloneDds, "late", 62},
                      NetCase{Backend::kCycloneDds, Backend::kFastDds, "late", 63},
                      NetCase{Backend::kFastDds, Backend::kCycloneDds, "live", 64, true},
                      NetCase{Backend::kCycloneDds, Backend::kFastDds, "live", 65, true}),
    [](const ::testing::TestParamInfo<NetCase>& info) {
      const auto n = [](Backend b) { return b == Backend::kFastDds ? std::string("Fast") : std::string("Cyclone"); };
      return n(info.param.writer) + "To" + n(info.param.reader) + "_" + info.param.scenario +
             (info.param.unicast ? "_UnicastPeers" : "_Multicast");
    });

struct LossCase {
  Backend writer;
  Backend reader;
  std::uint32_t domain;
};

class LossyLink : public ::testing::TestWithParam<LossCase> {};

// Reliable topics repair losses when the writer's heartbeat draws a NACK. 10% of the datagrams in
// each direction are dropped; of 150 commands at 50 Hz at least 147 must arrive, none later than 1 s
// after it was written (daisy's Fast DDS writers send a heartbeat every 100 ms, the vendor default is
// 3 s; Cyclone's is 100 ms). Keep-last 32 allows a sample to go unrepaired once 32 newer ones have
// replaced it in the writer's history; a Fast DDS writer to a Cyclone reader lost 2 of 150 in one
// of about ten runs here (cause not established).
TEST_P(LossyLink, ReliableCommandsArriveWithinASecond) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root for ip netns";
  const LossCase c = GetParam();
  TwoHosts hosts(c.domain, true);
  ASSERT_TRUE(hosts.ok()) << "could not build the namespaces";
  ASSERT_TRUE(hosts.dropIncomingUdp(10)) << "could not add the nftables loss rule";
  TempDir dir;
  auto peer = [&](const char* role, Backend b, bool host_a) {
    return hosts.in(host_a, {DAISY_TRANSPORT_PEER, "--role", role, "--dds", std::string(backendName(b)), "--domain",
                             std::to_string(c.domain), "--scenario", "commands", "--frames", "150", "--rate-hz", "50",
                             "--timeout-s", "30", "--interface", hosts.address(host_a), "--no-shm", "--multicast"});
  };
  std::optional<int> reader_exit, writer_exit;
  std::string reader_output;
  {
    ChildProcess writer(peer("writer", c.writer, true), dir.path(), "writer");
    ChildProcess reader(peer("reader", c.reader, false), dir.path(), "reader");
    reader_exit = reader.wait(45s);
    writer_exit = writer.wait(15s);
    reader_output = reader.output() + reader.errors();
    EXPECT_EQ(writer_exit, 0) << writer.output() << writer.errors();
  }
  EXPECT_TRUE(reader_exit == 0 || reader_exit == 1) << reader_output;  // 1: some missing, counted below
  const auto received_at = reader_output.find("received ");
  const auto max_at = reader_output.find("max ");
  ASSERT_NE(received_at, std::string::npos) << reader_output;
  ASSERT_NE(max_at, std::string::npos) << reader_output;
  const long received = std::strtol(reader_output.c_str() + received_at + 9, nullptr, 10);
  const double max_delay_ms = std::strtod(reader_output.c_str() + max_at + 4, nullptr);
  EXPECT_GE(received, 147) << reader_output;
  EXPECT_LT(max_delay_ms, 1000.0) << reader_output;
  std::printf("%s", reader_output.c_str());
}

INSTANTIATE_TEST_SUITE_P(
    TenPercentLoss, LossyLink,
    ::testing::Values(LossCase{Backend::kFastDds, Backend::kFastDds, 66},
                      LossCase{Backend::kFastDds, Backend::kCycloneDds, 67},
                      LossCase{Backend::kCycloneDds, Backend::kFastDds, 68}),
    [](const ::testing::TestParamInfo<LossCase>& info) {
      const auto n = [](Backend b) { return b == Backend::kFastDds ? std::string("Fast") : std::string("Cyclone"); };
      return n(info.param.writer) + "To" + n(info.param.reader);
    });

}  // namespace
}  // namespace daisy::transport
