#include "runtime/network_options.hpp"

#include <arpa/inet.h>
#include <netdb.h>

#include <stdexcept>

namespace daisy::runtime {
namespace {

/// `host` as an IPv4 address: itself when it is one, else its first A record.
std::string resolveIpv4(const std::string& host, const std::string& what) {
  in_addr addr{};
  if (inet_pton(AF_INET, host.c_str(), &addr) == 1) return host;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  addrinfo* found = nullptr;
  const int rc = ::getaddrinfo(host.c_str(), nullptr, &hints, &found);
  if (rc != 0 || found == nullptr) throw std::runtime_error(what + " '" + host + "': " + ::gai_strerror(rc));
  char text[INET_ADDRSTRLEN] = {};
  ::inet_ntop(AF_INET, &reinterpret_cast<sockaddr_in*>(found->ai_addr)->sin_addr, text, sizeof text);
  ::freeaddrinfo(found);
  return text;
}

}  // namespace

void addNetworkOptions(CLI::App& app, NetworkOptions& options) {
  app.add_option("--peer", options.peers, "Unicast discovery peer (IPv4 address or host name); repeatable");
  app.add_option("--interface", options.interfaces, "Network interface address to use (IPv4); repeatable");
  app.add_flag("--no-multicast", options.no_multicast, "Discover by --peer (or --discovery-server) only");
  app.add_flag("--loopback", options.loopback, "Loopback only: 127.0.0.1, no multicast");
  app.add_flag("--no-shared-memory", options.no_shared_memory,
               "Fast DDS: no shared-memory transport (processes that do not share /dev/shm)");
  app.add_option("--discovery-server", options.discovery_server,
                 "Fast DDS: host:port of a discovery server (`fastdds discovery -i 0`)");
}

std::string mergeNetworkFile(const std::string& path, const CLI::App& app, NetworkOptions& options) {
  NetworkOptions from_file;
  CLI::App reader;
  addNetworkOptions(reader, from_file);
  reader.set_config("--config");
  reader.allow_config_extras(CLI::config_extras_mode::error);
  try {
    reader.parse(std::vector<std::string>{path, "--config"});
  } catch (const CLI::ParseError& e) {
    return "--config " + path + ": " + e.what();
  }
  const auto given = [&](const char* name) { return app.get_option_no_throw(name) && app.count(name) > 0; };
  if (!given("--peer")) options.peers = from_file.peers;
  if (!given("--interface")) options.interfaces = from_file.interfaces;
  if (!given("--no-multicast")) options.no_multicast = from_file.no_multicast;
  if (!given("--loopback")) options.loopback = from_file.loopback;
  if (!given("--no-shared-memory")) options.no_shared_memory = from_file.no_shared_memory;
  if (!given("--discovery-server")) options.discovery_server = from_file.discovery_server;
  return {};
}

transport::ParticipantOptions participantOptionsFor(transport::Backend backend, std::uint32_t domain,
                                                    const std::string& name, const NetworkOptions& network) {
  transport::ParticipantOptions p = network.loopback ? transport::ParticipantOptions::loopback(backend, domain)
                                                     : transport::ParticipantOptions{};
  p.backend = backend;
  p.domain_id = domain;
  p.name = name;
  p.shared_memory = !network.no_shared_memory;
  if (network.loopback) return p;
  p.interfaces = network.interfaces;
  for (const std::string& peer : network.peers) p.peers.push_back(resolveIpv4(peer, "peer"));
  p.multicast = !network.no_multicast;
  if (!network.discovery_server.empty()) {
    const auto colon = network.discovery_server.rfind(':');
    if (colon == std::string::npos) throw std::runtime_error("discovery server '" + network.discovery_server + "': not host:port");
    p.discovery_server =
        resolveIpv4(network.discovery_server.substr(0, colon), "discovery server") + network.discovery_server.substr(colon);
  }
  return p;
}

}  // namespace daisy::runtime
