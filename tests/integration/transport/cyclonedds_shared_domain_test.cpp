// A Cyclone DDS domain shared with other Cyclone code of the same process: Cyclone allows one
// domain object per domain id and process, so daisy must join a domain the process created
// through the C API, leave it alive when its participants go, and the other code must be able to
// join a domain daisy created. Real traffic on loopback, in one process.

#include <dds/dds.h>
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "transport/cyclonedds/cyclonedds_qos.hpp"
#include "transport/participant.hpp"

namespace daisy::transport {
namespace {

using namespace std::chrono_literals;

constexpr std::uint32_t kForeignFirst = 80;
constexpr std::uint32_t kDaisyFirst = 81;

msg::Heartbeat heartbeat(std::uint64_t sequence) {
  msg::Heartbeat h;
  h.service_id = 7;
  h.instance_id = 1;
  h.service_name = "shared-domain";
  h.stamp_ns = 1;
  h.sequence_number = sequence;
  return h;
}

/// Writes on one daisy participant, reads on another of the same domain: true once a sample arrives.
bool daisyTrafficFlows(std::uint32_t domain) {
  Participant writer_side(ParticipantOptions::loopback(Backend::kCycloneDds, domain));
  Participant reader_side(ParticipantOptions::loopback(Backend::kCycloneDds, domain));
  auto writer = writer_side.createWriter<msg::Heartbeat>("daisy/test/shared_domain");
  auto reader = reader_side.createReader<msg::Heartbeat>("daisy/test/shared_domain");
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  for (std::uint64_t seq = 1; std::chrono::steady_clock::now() < deadline; ++seq) {
    writer.write(heartbeat(seq));
    if (!reader.take().empty()) return true;
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

TEST(CycloneSharedDomain, DaisyJoinsADomainTheProcessCreatedAndLeavesItAlive) {
  const std::string config =
      cyclonedds::configXml(ParticipantOptions::loopback(Backend::kCycloneDds, kForeignFirst));
  const dds_entity_t domain = dds_create_domain(kForeignFirst, config.c_str());
  ASSERT_GT(domain, 0) << dds_strretcode(domain);
  EXPECT_TRUE(daisyTrafficFlows(kForeignFirst));
  // daisy's participants are gone; the domain is still its creator's.
  const dds_entity_t participant = dds_create_participant(kForeignFirst, nullptr, nullptr);
  EXPECT_GT(participant, 0) << dds_strretcode(participant);
  EXPECT_EQ(dds_delete(domain), DDS_RETCODE_OK);
}

TEST(CycloneSharedDomain, OtherCodeJoinsADomainDaisyCreated) {
  Participant daisy_side(ParticipantOptions::loopback(Backend::kCycloneDds, kDaisyFirst));
  // Cyclone refuses a second domain object for the id; a participant joins the existing one.
  EXPECT_EQ(dds_create_domain(kDaisyFirst, nullptr), DDS_RETCODE_PRECONDITION_NOT_MET);
  const dds_entity_t participant = dds_create_participant(kDaisyFirst, nullptr, nullptr);
  ASSERT_GT(participant, 0) << dds_strretcode(participant);
  EXPECT_TRUE(daisyTrafficFlows(kDaisyFirst));
  EXPECT_EQ(dds_delete(participant), DDS_RETCODE_OK);
}

}  // namespace
}  // namespace daisy::transport
