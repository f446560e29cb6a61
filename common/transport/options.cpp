#include "transport/options.hpp"

#include <arpa/inet.h>

#include <cstdlib>

namespace daisy::transport {
namespace {

bool isIpv4(const std::string& text) {
  in_addr addr{};
  return inet_pton(AF_INET, text.c_str(), &addr) == 1;
}

}  // namespace

std::string_view backendName(Backend backend) {
  return backend == Backend::kFastDds ? "fastdds" : "cyclonedds";
}

std::optional<Backend> parseBackend(std::string_view name) {
  if (name == "fastdds") return Backend::kFastDds;
  if (name == "cyclonedds") return Backend::kCycloneDds;
  return std::nullopt;
}

Backend defaultBackend() {
  const char* env = std::getenv("DAISY_DDS");
  if (env == nullptr || *env == '\0') return Backend::kFastDds;
  if (auto backend = parseBackend(env)) return *backend;
  throw TransportError(std::string("DAISY_DDS: unknown backend '") + env +
                       "' (expected fastdds or cyclonedds)");
}

bool backendAvailable(Backend backend) {
#ifdef DAISY_HAVE_FASTDDS
  if (backend == Backend::kFastDds) return true;
#endif
#ifdef DAISY_HAVE_CYCLONEDDS
  if (backend == Backend::kCycloneDds) return true;
#endif
  (void)backend;
  return false;
}

std::string ParticipantOptions::validate() const {
  if (domain_id > 232) return "domain_id: " + std::to_string(domain_id) + " is above 232";
  if (!backendAvailable(backend)) {
    return "backend: " + std::string(backendName(backend)) + " is not built in";
  }
  for (const auto& address : interfaces) {
    if (!isIpv4(address)) return "interfaces: '" + address + "' is not an IPv4 address";
  }
  for (const auto& address : peers) {
    if (!isIpv4(address)) return "peers: '" + address + "' is not an IPv4 address";
  }
  if (!discovery_server.empty()) {
    if (backend != Backend::kFastDds) return "discovery_server: only the fastdds backend has one";
    const auto colon = discovery_server.rfind(':');
    if (colon == std::string::npos || !isIpv4(discovery_server.substr(0, colon))) {
      return "discovery_server: '" + discovery_server + "' is not ip:port";
    }
    const std::string port = discovery_server.substr(colon + 1);
    char* end = nullptr;
    const long value = std::strtol(port.c_str(), &end, 10);
    if (port.empty() || *end != '\0' || value <= 0 || value > 65535) {
      return "discovery_server: port '" + port + "' is not 1..65535";
    }
  }
  if (!multicast && peers.empty() && discovery_server.empty()) {
    return "peers: multicast is off and there are no peers and no discovery server";
  }
  if (large.max_message_bytes < 1400 || large.max_message_bytes > 65500) {
    return "large.max_message_bytes: must be 1400..65500";
  }
  if (large.fragment_bytes < 1024 || large.fragment_bytes + 1000 > large.max_message_bytes) {
    return "large.fragment_bytes: must be 1024..max_message_bytes-1000";
  }
  if (large.shm_segment_bytes < 1024u * 1024u) return "large.shm_segment_bytes: below 1 MiB";
  return {};
}

}  // namespace daisy::transport
