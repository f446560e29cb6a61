#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <chrono>
#include <cstring>
#include <thread>

#include "raw_samples.hpp"
#include "transport/fastdds/fastdds_convert.hpp"

namespace daisy::transport::testing {
namespace {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

/// VehiclePose's type, except that the sample with vehicle_id 1 goes out with its `sources` length set
/// to 0xFFFFFFFF: a few hundred bytes that announce 4 G elements.
class HugeSequenceVehiclePoseType final : public ::daisy::VehiclePosePubSubType {
 public:
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    if (!::daisy::VehiclePosePubSubType::serialize(data, payload)) return false;
    if (static_cast<::daisy::VehiclePose*>(data)->vehicle_id() != 1) return true;
    // Encapsulation (4), vehicle_id, source_id, stamp_ns (8 each), T_G_V (7 doubles), covariance (36).
    constexpr std::uint32_t kSourcesLength = 4 + 3 * 8 + 7 * 8 + 36 * 8;
    if (payload->length < kSourcesLength + 4) return false;
    std::uint32_t length = 0;
    std::memcpy(&length, payload->data + kSourcesLength, 4);
    if (length != static_cast<::daisy::VehiclePose*>(data)->sources().size()) return false;  // layout changed
    length = 0xFFFFFFFFu;
    std::memcpy(payload->data + kSourcesLength, &length, 4);
    return true;
  }
};

template <class Plain>
int publish(const RawWriterArgs& args, const Plain& bad, const Plain& good,
            eprosima::fastdds::dds::TopicDataType* type_support = new typename fastdds::FastTypes<Plain>::PubSubType()) {
  using Fast = typename fastdds::FastTypes<Plain>::Type;
  dds::DomainParticipantQos pqos;
  pqos.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.push_back("127.0.0.1");
  pqos.transport().user_transports.push_back(udp);
  Locator_t peer;
  IPLocator::setIPv4(peer, "127.0.0.1");
  pqos.wire_protocol().builtin.initialPeersList.push_back(peer);
  Locator_t unicast;
  IPLocator::setIPv4(unicast, "127.0.0.1");
  pqos.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(unicast);
  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipant* participant = factory->create_participant(args.domain, pqos);
  if (participant == nullptr) return 10;
  dds::TypeSupport type(type_support);
  type.register_type(participant);
  dds::Topic* topic = participant->create_topic(args.topic, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
  dds::Publisher* publisher = participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  dds::DataWriterQos wqos;
  wqos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  wqos.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  wqos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  wqos.history().depth = 8;
  dds::DataWriter* writer = publisher->create_datawriter(topic, wqos);
  if (writer == nullptr) return 11;
  Fast sample;
  fastdds::toFast(bad, sample);
  bool ok = writer->write(&sample);
  fastdds::toFast(good, sample);
  ok = writer->write(&sample) && ok;
  // Stay until the reader has matched and gone (or the timeout), so TRANSIENT_LOCAL serves it.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(args.timeout_s);
  bool seen = false;
  while (std::chrono::steady_clock::now() < deadline && !stopRequested()) {
    dds::PublicationMatchedStatus status;
    writer->get_publication_matched_status(status);
    if (status.current_count > 0) seen = true;
    if (seen && status.current_count == 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  participant->delete_contained_entities();
  factory->delete_participant(participant);
  return ok ? 0 : 12;
}

}  // namespace

int runRawFastDdsWriter(const RawWriterArgs& args) {
  switch (args.bad_case) {
    case BadCase::kNanPose:
    case BadCase::kIndefiniteCovariance:
    case BadCase::kZeroStamp:
      return publish(args, badVehiclePose(args.bad_case), makeSample<msg::VehiclePose>(2, 1));
    case BadCase::kAsymmetricCovariance:
      return publish(args, badTargetEstimate(), makeSample<msg::TargetEstimate>(2, 1));
    case BadCase::kImageSize:
      return publish(args, badImage(), makeSample<msg::Image>(2, 1));
    case BadCase::kHugeSequence:
      return publish(args, makeSample<msg::VehiclePose>(1, 1), makeSample<msg::VehiclePose>(2, 1),
                     new HugeSequenceVehiclePoseType());
  }
  return 13;
}

}  // namespace daisy::transport::testing
