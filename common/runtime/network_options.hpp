#pragma once
/// How a process joins the network, as every daisy service and the `daisy` tool's commands take it:
/// `--peer`, `--interface`, `--no-multicast`, `--loopback`, `--no-shared-memory`, `--discovery-server`,
/// and `--config FILE` (TOML, the same keys) for the files deploy/compose mounts into containers.

#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "transport/options.hpp"

namespace daisy::runtime {

struct NetworkOptions {
  /// Unicast discovery peers: IPv4 addresses or host names (resolved once, at start).
  std::vector<std::string> peers;
  /// IPv4 addresses of the interfaces to use; empty: the vendor's choice.
  std::vector<std::string> interfaces;
  bool no_multicast = false;
  bool loopback = false;  ///< loopback only (127.0.0.1), as tests and `daisy demo` run
  /// Fast DDS: leave the shared-memory transport out (containers that do not share /dev/shm).
  bool no_shared_memory = false;
  /// Fast DDS: "host:port" of a discovery server (fastdds discovery -i 0); this process is its client.
  std::string discovery_server;
};

/// Adds the network options to `app`, writing into `options` (which must outlive the parse).
void addNetworkOptions(CLI::App& app, NetworkOptions& options);

/// Reads the network keys of a TOML file (peer, interface, no-multicast, loopback, no-shared-memory,
/// discovery-server) into `options`, leaving the fields whose option `app` already took from its command
/// line. Returns "" or one line naming the problem.
std::string mergeNetworkFile(const std::string& path, const CLI::App& app, NetworkOptions& options);

/// The participant options for `network`, host names of peers and of the discovery server resolved to
/// IPv4. Throws std::runtime_error naming a name that does not resolve.
transport::ParticipantOptions participantOptionsFor(transport::Backend backend, std::uint32_t domain,
                                                    const std::string& name, const NetworkOptions& network);

}  // namespace daisy::runtime
