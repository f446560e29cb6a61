#include "transport/options.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

#include "transport/qos.hpp"

namespace daisy::transport {
namespace {

class EnvGuard {
 public:
  explicit EnvGuard(const char* value) {
    if (const char* old = std::getenv("DAISY_DDS")) old_ = old, had_ = true;
    if (value) setenv("DAISY_DDS", value, 1); else unsetenv("DAISY_DDS");
  }
  ~EnvGuard() {
    if (had_) setenv("DAISY_DDS", old_.c_str(), 1); else unsetenv("DAISY_DDS");
  }

 private:
  std::string old_;
  bool had_ = false;
};

TEST(Backend, ParsesBothNamesAndRejectsOthers) {
  EXPECT_EQ(parseBackend("fastdds"), Backend::kFastDds);
  EXPECT_EQ(parseBackend("cyclonedds"), Backend::kCycloneDds);
  EXPECT_FALSE(parseBackend("FastDDS").has_value());
  EXPECT_FALSE(parseBackend("").has_value());
  EXPECT_EQ(backendName(Backend::kCycloneDds), "cyclonedds");
}

TEST(Backend, DefaultIsFastDdsWithoutEnvironment) {
  EnvGuard env(nullptr);
  EXPECT_EQ(defaultBackend(), Backend::kFastDds);
}

TEST(Backend, DefaultFollowsDaisyDds) {
  EnvGuard env("cyclonedds");
  EXPECT_EQ(defaultBackend(), Backend::kCycloneDds);
}

TEST(Backend, UnknownDaisyDdsIsAnErrorNamingTheValue) {
  EnvGuard env("opendds");
  try {
    defaultBackend();
    FAIL() << "no exception";
  } catch (const TransportError& e) {
    EXPECT_STREQ(e.what(), "DAISY_DDS: unknown backend 'opendds' (expected fastdds or cyclonedds)");
  }
}

TEST(ParticipantOptions, LoopbackIsValid) {
  EXPECT_EQ(ParticipantOptions::loopback(Backend::kFastDds, 5).validate(), "");
  EXPECT_EQ(ParticipantOptions::loopback(Backend::kCycloneDds, 5).validate(), "");
}

TEST(ParticipantOptions, NamesTheBadField) {
  auto o = ParticipantOptions::loopback(Backend::kFastDds, 5);
  o.domain_id = 300;
  EXPECT_EQ(o.validate(), "domain_id: 300 is above 232");
  o = ParticipantOptions::loopback(Backend::kFastDds, 5);
  o.peers.push_back("10.0.0.300");
  EXPECT_EQ(o.validate(), "peers: '10.0.0.300' is not an IPv4 address");
  o = ParticipantOptions::loopback(Backend::kFastDds, 5);
  o.interfaces = {"eth0"};
  EXPECT_EQ(o.validate(), "interfaces: 'eth0' is not an IPv4 address");
  o = ParticipantOptions::loopback(Backend::kCycloneDds, 5);
  o.discovery_server = "127.0.0.1:11811";
  EXPECT_EQ(o.validate(), "discovery_server: only the fastdds backend has one");
  o = ParticipantOptions::loopback(Backend::kFastDds, 5);
  o.discovery_server = "127.0.0.1:0";
  EXPECT_EQ(o.validate(), "discovery_server: port '0' is not 1..65535");
  o = ParticipantOptions::loopback(Backend::kFastDds, 5);
  o.peers.clear();
  EXPECT_EQ(o.validate(), "peers: multicast is off and there are no peers and no discovery server");
  o = ParticipantOptions::loopback(Backend::kFastDds, 5);
  o.large.fragment_bytes = 65000;
  EXPECT_EQ(o.validate(), "large.fragment_bytes: must be 1024..max_message_bytes-1000");
}

TEST(Qos, ProfilesMatchTheTopicTable) {
  const Qos image = defaultQos<msg::Image>();
  EXPECT_EQ(image.reliability, Reliability::kBestEffort);
  EXPECT_EQ(image.durability, Durability::kVolatile);
  const Qos info = defaultQos<msg::CameraInfo>();
  EXPECT_EQ(info.reliability, Reliability::kReliable);
  EXPECT_EQ(info.durability, Durability::kTransientLocal);
  const Qos map = defaultQos<msg::TargetEstimate>();
  EXPECT_EQ(map.durability, Durability::kTransientLocal);
  EXPECT_EQ(map.depth, 1);
  const Qos pose = defaultQos<msg::VehiclePose>();
  EXPECT_EQ(pose.reliability, Reliability::kReliable);
  EXPECT_EQ(pose.depth, 1);
  EXPECT_EQ(defaultQos<msg::UavError>().reliability, Reliability::kReliable);
  // Cyclone DDS 0.10 takes [A-Za-z0-9_/] only: other characters of a camera name become '_'.
  EXPECT_EQ(topics::image("wmr1-fwd"), "daisy/camera/wmr1_fwd/image");
  EXPECT_EQ(topics::image("cam.1/left"), "daisy/camera/cam_1_left/image");
  EXPECT_EQ(topics::image("Cam_2"), "daisy/camera/Cam_2/image");
}

}  // namespace
}  // namespace daisy::transport
