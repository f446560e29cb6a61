#include "transport/cyclonedds/cyclonedds_qos.hpp"

#include <cstdlib>
#include <sstream>

namespace daisy::transport::cyclonedds {
namespace {
constexpr int kMaxQueuedRexmitMessages = 20000;
constexpr long kMaxQueuedRexmitBytes = 16L << 20;
}  // namespace

/// The Cyclone XML configuration daisy's options stand for (large-sample profile included).
std::string configXml(const ParticipantOptions& options) {
  std::ostringstream xml;
  xml << "<CycloneDDS><Domain id=\"any\"><General>";
  if (!options.interfaces.empty()) {
    xml << "<Interfaces>";
    for (const auto& address : options.interfaces) xml << "<NetworkInterface address=\"" << address << "\"/>";
    xml << "</Interfaces>";
  }
  // Multicast for discovery only, data by unicast: Debian's Fast DDS 2.9.1 aborts (an assertion in its
  // statistics, OutputTrafficManager) when it sends to the multicast data locator a Cyclone reader
  // announces, as the simulator did in a compose fleet; and images sent to every host of a Wi-Fi are
  // a flood.
  xml << "<AllowMulticast>" << (options.multicast ? "spdp" : "false") << "</AllowMulticast>";
  xml << "<MaxMessageSize>" << options.large.max_message_bytes << "B</MaxMessageSize>";
  xml << "<FragmentSize>" << options.large.fragment_bytes << "B</FragmentSize>";
  // A retransmitted fragment must fit in one retransmit message, else a lost fragment stalls
  // the reliable protocol for good (the default is 1456 B).
  xml << "<MaxRexmitMessageSize>" << options.large.max_message_bytes << "B</MaxRexmitMessageSize>";
  xml << "</General><Discovery><ParticipantIndex>auto</ParticipantIndex>"
      << "<MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>"
      // A participant announces itself every second (default 30 s, capped by the 10 s lease): a peer that
      // dropped it during a cut link of a few seconds finds it again at once, not up to 8 s later (the
      // fleet map's digests agreed 6-7 s after a 10 s cut, tests/integration/pipeline/fleet_hosts.py).
      << "<SPDPInterval>1s</SPDPInterval>";
  if (!options.peers.empty()) {
    xml << "<Peers>";
    for (const auto& address : options.peers) xml << "<Peer address=\"" << address << "\"/>";
    xml << "</Peers>";
  }
  // A 720p RGB frame is 2.7 MB: defragmentation needs receive buffers well above the 1 MiB default.
  xml << "</Discovery><Sizing><ReceiveBufferSize>16MiB</ReceiveBufferSize></Sizing><Internal>"
      << "<SocketReceiveBufferSize min=\"default\" max=\"" << options.large.socket_buffer_bytes << "B\"/>"
      << "<SocketSendBufferSize min=\"default\" max=\"" << options.large.socket_buffer_bytes << "B\"/>"
      << "<Watermarks><WhcHigh>16MB</WhcHigh></Watermarks>"
      // A late joiner of the fleet map asks for every record at once; the default retransmit queue (200
      // samples, 512 kB per NACK) served 50,000 records in 22 s on loopback (tests/bench/map).
      << "<MaxQueuedRexmitMessages>" << kMaxQueuedRexmitMessages << "</MaxQueuedRexmitMessages>"
      << "<MaxQueuedRexmitBytes>" << kMaxQueuedRexmitBytes << "B</MaxQueuedRexmitBytes>"
      // Samples of writers with transport priority >= 1 (daisy's reliable ones) are delivered on the
      // receive thread; the rest (best effort: images) through the delivery queue, so that converting a
      // 2.7 MB frame never stalls the thread that drains the socket (a stall of two frame periods
      // overflows the receive buffer, and best effort resends nothing).
      << "<SynchronousDeliveryPriorityThreshold>1</SynchronousDeliveryPriorityThreshold>"
      // Fast DDS finds the instance of a dispose or unregister by its key hash only.
      << "<GenerateKeyhash>true</GenerateKeyhash>"
      << "</Internal>";
  // DAISY_CYCLONEDDS_TRACE=<file>: Cyclone's own protocol trace, for debugging interop.
  if (const char* trace = std::getenv("DAISY_CYCLONEDDS_TRACE"); trace != nullptr && *trace != '\0') {
    xml << "<Tracing><Verbosity>finest</Verbosity><OutputFile>" << trace << "</OutputFile></Tracing>";
  }
  xml << "</Domain></CycloneDDS>";
  return xml.str();
}

void applyQos(const Qos& qos, dds_qos_t* q, bool writer) {
  dds_qset_reliability(q, qos.reliability == Reliability::kReliable ? DDS_RELIABILITY_RELIABLE
                                                                    : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(qos.max_blocking_ms));
  dds_qset_durability(q, qos.durability == Durability::kTransientLocal ? DDS_DURABILITY_TRANSIENT_LOCAL
                                                                       : DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, qos.history == History::kKeepAll ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST,
                   qos.depth);
  if (writer) {
    // Against SynchronousDeliveryPriorityThreshold in configXml: reliable samples are delivered on the
    // receive thread (lowest latency; a lost datagram is resent), best-effort ones through a queue.
    dds_qset_transport_priority(q, qos.reliability == Reliability::kReliable ? 1 : 0);
    dds_qset_writer_data_lifecycle(q, false);
    // Cyclone serves late joiners from the durability-service history (default: keep last 1);
    // make it the writer's history, as Fast DDS does.
    dds_qset_durability_service(q, 0, qos.history == History::kKeepAll ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST,
                                qos.depth, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  }
}

}  // namespace daisy::transport::cyclonedds
