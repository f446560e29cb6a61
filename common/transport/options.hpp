#pragma once
/// How a participant joins DDS: which vendor, which domain, which network. Every service passes
/// these through from its command line (`--dds`, `--domain`, `--peer`, ...).

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace daisy::transport {

enum class Backend : std::uint8_t { kFastDds, kCycloneDds };

/// "fastdds" or "cyclonedds".
std::string_view backendName(Backend backend);
/// Parses "fastdds" / "cyclonedds"; nullopt for anything else.
std::optional<Backend> parseBackend(std::string_view name);
/// The backend named by the environment variable DAISY_DDS, else Fast DDS.
/// Throws TransportError if DAISY_DDS is set to an unknown name.
Backend defaultBackend();
/// Whether this build contains the backend.
bool backendAvailable(Backend backend);

/// Sizes for large samples (images up to 1280x720 RGB at 30 Hz). The defaults are daisy's
/// large-sample profile; they are applied to every participant, not left to hand-written XML.
struct LargeSampleOptions {
  /// Fast DDS shared-memory segment per participant (the vendor default, 512 KB, silently drops
  /// best-effort samples above it).
  std::uint32_t shm_segment_bytes = 32u * 1024u * 1024u;
  /// Largest UDP datagram (Cyclone MaxMessageSize, Fast DDS UDP maxMessageSize).
  std::uint32_t max_message_bytes = 65500;
  /// Cyclone fragment size: the payload of one DATA_FRAG.
  std::uint32_t fragment_bytes = 62000;
  /// Socket send and receive buffer request (the kernel caps it at net.core.[rw]mem_max).
  std::uint32_t socket_buffer_bytes = 4u * 1024u * 1024u;
};

/// Everything a participant needs; `validate()` names the first bad field.
struct ParticipantOptions {
  Backend backend = Backend::kFastDds;
  std::uint32_t domain_id = 0;  ///< 0..232 (RTPS port mapping)
  std::string name = "daisy";   ///< participant name, shown by DDS tools
  /// IPv4 addresses of the interfaces to use; empty: the vendor's default choice.
  std::vector<std::string> interfaces;
  /// Unicast discovery peers (IPv4 addresses), for networks without multicast.
  std::vector<std::string> peers;
  /// false: discovery by the peers (or discovery server) only, no multicast.
  bool multicast = true;
  /// Fast DDS only: "ip:port" of a fast-discovery-server (server id 0); this participant is its client.
  std::string discovery_server;
  /// Fast DDS only: use the shared-memory transport between processes of one host.
  bool shared_memory = true;
  LargeSampleOptions large;

  /// Loopback only: interface 127.0.0.1, peer 127.0.0.1, no multicast. Tests and benchmarks use it.
  static ParticipantOptions loopback(Backend backend, std::uint32_t domain_id) {
    ParticipantOptions options;
    options.backend = backend;
    options.domain_id = domain_id;
    options.interfaces = {"127.0.0.1"};
    options.peers = {"127.0.0.1"};
    options.multicast = false;
    return options;
  }
  /// Empty if the options are usable, else "field: problem".
  std::string validate() const;
};

/// Creating DDS entities failed (bad options, vendor refused). Thrown only at set-up, never from a
/// DDS callback.
class TransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace daisy::transport
