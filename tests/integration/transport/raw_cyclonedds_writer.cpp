#include <dds/dds.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "raw_samples.hpp"
#include "transport/cyclonedds/cyclonedds_convert.hpp"

namespace daisy::transport::testing {
namespace {

template <class Plain>
int publish(const RawWriterArgs& args, const Plain& bad, const Plain& good) {
  using C = typename cyclonedds::CycloneTypes<Plain>::Type;
  const std::string config =
      "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface address=\"127.0.0.1\"/>"
      "</Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery>"
      "<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>"
      "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery></Domain></CycloneDDS>";
  const dds_entity_t domain = dds_create_domain(args.domain, config.c_str());
  if (domain < 0) return 10;
  const dds_entity_t participant = dds_create_participant(args.domain, nullptr, nullptr);
  const dds_entity_t topic =
      dds_create_topic(participant, cyclonedds::CycloneTypes<Plain>::descriptor(), args.topic.c_str(), nullptr, nullptr);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 8);
  dds_qset_durability_service(qos, 0, DDS_HISTORY_KEEP_LAST, 8, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                              DDS_LENGTH_UNLIMITED);
  const dds_entity_t writer = dds_create_writer(participant, topic, qos, nullptr);
  dds_delete_qos(qos);
  if (participant < 0 || topic < 0 || writer < 0) return 11;
  cyclonedds::CycloneScratch scratch;
  C sample{};
  cyclonedds::toCyclone(bad, sample, scratch);
  const dds_return_t bad_rc = dds_write(writer, &sample);
  if (bad_rc != DDS_RETCODE_OK) std::fprintf(stderr, "raw cyclonedds: write of the bad sample failed: %s\n", dds_strretcode(bad_rc));
  bool ok = bad_rc == DDS_RETCODE_OK;
  C good_sample{};
  cyclonedds::CycloneScratch good_scratch;
  cyclonedds::toCyclone(good, good_sample, good_scratch);
  ok = dds_write(writer, &good_sample) == DDS_RETCODE_OK && ok;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(args.timeout_s);
  bool seen = false;
  while (std::chrono::steady_clock::now() < deadline && !stopRequested()) {
    dds_publication_matched_status_t status{};
    dds_get_publication_matched_status(writer, &status);
    if (status.current_count > 0) seen = true;
    if (seen && status.current_count == 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  dds_delete(domain);
  return ok ? 0 : 12;
}

}  // namespace

int runRawCycloneDdsWriter(const RawWriterArgs& args) {
  switch (args.bad_case) {
    case BadCase::kNanPose:
    case BadCase::kIndefiniteCovariance:
    case BadCase::kZeroStamp:
      return publish(args, badVehiclePose(args.bad_case), makeSample<msg::VehiclePose>(2, 1));
    case BadCase::kAsymmetricCovariance:
      return publish(args, badTargetEstimate(), makeSample<msg::TargetEstimate>(2, 1));
    case BadCase::kImageSize:
      return publish(args, badImage(), makeSample<msg::Image>(2, 1));
    case BadCase::kHugeSequence:  // the Fast DDS writer's only
      return 13;
  }
  return 13;
}

}  // namespace daisy::transport::testing
