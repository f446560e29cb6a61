#include "transport/fastdds/fastdds_qos.hpp"

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <algorithm>
#include <cstdint>
#include <string>

namespace daisy::transport::fastdds {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using eprosima::fastrtps::rtps::IPLocator;

namespace {
constexpr std::uint32_t kHeartbeatPeriodNs = 100000000u;
constexpr std::uint32_t kShmPortQueueMessages = 16384;
}  // namespace

dds::DomainParticipantQos participantQos(const ParticipantOptions& options) {
  dds::DomainParticipantQos pqos = dds::PARTICIPANT_QOS_DEFAULT;
  pqos.name(options.name);
  pqos.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->sendBufferSize = options.large.socket_buffer_bytes;
  udp->receiveBufferSize = options.large.socket_buffer_bytes;
  udp->maxMessageSize = options.large.max_message_bytes;
  // Unicast discovery sends SPDP to the ports of participant ids 0..maxInitialPeersRange-1 of each peer
  // (vendor default 4): two participants of one host with ids above that never met, so a pipeline of
  // eight processes on loopback lost camera -> feature. 60, as Cyclone's MaxAutoParticipantIndex.
  udp->maxInitialPeersRange = 60;
  for (const auto& address : options.interfaces) udp->interfaceWhiteList.push_back(address);
  pqos.transport().user_transports.push_back(udp);
  if (options.shared_memory) {
    auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
    shm->segment_size(options.large.shm_segment_bytes);
    // A late joiner of the fleet map gets every record at once: with the vendor's port of 512 messages
    // the rest were dropped and repaired one heartbeat at a time (50,000 records in 23 s on one host,
    // 1.3 s over UDP; tests/bench/map).
    shm->port_queue_capacity(kShmPortQueueMessages);
    pqos.transport().user_transports.push_back(shm);
  }
  auto& builtin = pqos.wire_protocol().builtin;
  for (const auto& peer : options.peers) {
    rtps::Locator_t locator;
    locator.kind = LOCATOR_KIND_UDPv4;
    IPLocator::setIPv4(locator, peer);
    builtin.initialPeersList.push_back(locator);
  }
  builtin.avoid_builtin_multicast = true;
  // A participant learns of one that was already running only from that one's periodic announcement
  // (vendor default every 3 s): a restarted service then waited up to 3 s for its peers. Every 0.5 s
  // brings a restart under the 2 s goal; the lease (20 s) is unchanged.
  builtin.discovery_config.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(0, 500000000u);
  if (!options.multicast) {
    // Explicit metatraffic unicast locators and no multicast ones: SPDP goes to the peers only.
    const std::vector<std::string> addresses =
        options.interfaces.empty() ? std::vector<std::string>{"0.0.0.0"} : options.interfaces;
    for (const auto& address : addresses) {
      rtps::Locator_t locator;
      locator.kind = LOCATOR_KIND_UDPv4;
      IPLocator::setIPv4(locator, address);
      builtin.metatrafficUnicastLocatorList.push_back(locator);
    }
  }
  if (!options.discovery_server.empty()) {
    const auto colon = options.discovery_server.rfind(':');
    rtps::RemoteServerAttributes server;
    rtps::get_server_client_default_guidPrefix(0, server.guidPrefix);
    rtps::Locator_t locator;
    locator.kind = LOCATOR_KIND_UDPv4;
    IPLocator::setIPv4(locator, options.discovery_server.substr(0, colon));
    locator.port = static_cast<std::uint32_t>(std::stoul(options.discovery_server.substr(colon + 1)));
    server.metatrafficUnicastLocatorList.push_back(locator);
    builtin.discovery_config.discoveryProtocol = rtps::DiscoveryProtocol_t::CLIENT;
    builtin.discovery_config.m_DiscoveryServers.push_back(server);
  }
  return pqos;
}

dds::DataWriterQos writerQos(const Qos& qos) {
  dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = qos.reliability == Reliability::kReliable ? dds::RELIABLE_RELIABILITY_QOS
                                                                   : dds::BEST_EFFORT_RELIABILITY_QOS;
  q.reliability().max_blocking_time =
      eprosima::fastrtps::Duration_t(qos.max_blocking_ms / 1000, (qos.max_blocking_ms % 1000) * 1000000u);
  q.durability().kind = qos.durability == Durability::kTransientLocal ? dds::TRANSIENT_LOCAL_DURABILITY_QOS
                                                                      : dds::VOLATILE_DURABILITY_QOS;
  q.history().kind = qos.history == History::kKeepAll ? dds::KEEP_ALL_HISTORY_QOS : dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = qos.depth;
  // The vendor default allows 10 instances; a map holds one instance per target and source.
  q.resource_limits().max_instances = qos.max_instances;
  q.resource_limits().max_samples_per_instance = qos.history == History::kKeepAll ? 400 : std::max(qos.depth, 1);
  q.resource_limits().max_samples = qos.max_instances * q.resource_limits().max_samples_per_instance;
  q.resource_limits().allocated_samples = std::min(q.resource_limits().max_samples, 16);
  // An unregister is an unregister; disposing is a separate, explicit act.
  q.writer_data_lifecycle().autodispose_unregistered_instances = false;
  q.endpoint().history_memory_policy = rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  // No heartbeats piggybacked on samples: with them, a reliable keep-last-1 round trip of 921,600 B
  // took 570-770 us instead of 400-430 us (2.9 appends one whenever the history drops a sample not yet
  // acknowledged, i.e. on nearly every write, and each draws an ACKNACK). Repairs follow the periodic
  // heartbeat instead, every 100 ms (vendor default 3 s; Cyclone's default interval is 100 ms too).
  q.reliable_writer_qos().disable_heartbeat_piggyback = true;
  q.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, kHeartbeatPeriodNs);
  return q;
}

dds::DataReaderQos readerQos(const Qos& qos) {
  dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
  q.reliability().kind = qos.reliability == Reliability::kReliable ? dds::RELIABLE_RELIABILITY_QOS
                                                                   : dds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind = qos.durability == Durability::kTransientLocal ? dds::TRANSIENT_LOCAL_DURABILITY_QOS
                                                                      : dds::VOLATILE_DURABILITY_QOS;
  q.history().kind = qos.history == History::kKeepAll ? dds::KEEP_ALL_HISTORY_QOS : dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = qos.depth;
  q.resource_limits().max_instances = qos.max_instances;
  q.resource_limits().max_samples_per_instance = qos.history == History::kKeepAll ? 400 : std::max(qos.depth, 1);
  q.resource_limits().max_samples = qos.max_instances * q.resource_limits().max_samples_per_instance;
  q.resource_limits().allocated_samples = std::min(q.resource_limits().max_samples, 16);
  q.endpoint().history_memory_policy = rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  return q;
}

}  // namespace daisy::transport::fastdds
