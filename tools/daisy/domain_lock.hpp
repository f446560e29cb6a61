#pragma once
/// A claim on a DDS domain id among the processes of one host: an exclusive flock on
/// <dir>/daisy-domain-<N>.lock, held as long as the DomainLock lives (the kernel drops it when the
/// process dies, even by kill -9). `daisy demo` takes one and then checks that no heartbeat is seen
/// on the domain (other users of the domain do not take the lock).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace daisy::tools {

class DomainLock {
 public:
  /// Takes the lock of `domain` without waiting; nullopt when another process holds it or the
  /// lock file cannot be created.
  static std::optional<DomainLock> tryLock(std::uint32_t domain, const std::string& dir = "/tmp");

  DomainLock(DomainLock&& other) noexcept;
  DomainLock& operator=(DomainLock&& other) noexcept;
  DomainLock(const DomainLock&) = delete;
  DomainLock& operator=(const DomainLock&) = delete;
  ~DomainLock();

  std::uint32_t domain() const { return domain_; }
  const std::string& path() const { return path_; }

 private:
  DomainLock(std::uint32_t domain, int fd, std::string path) : domain_(domain), fd_(fd), path_(std::move(path)) {}
  std::uint32_t domain_ = 0;
  int fd_ = -1;
  std::string path_;
};

/// The order in which `daisy demo` tries domains: 231, 232 and 60..99 first (ids no test suite uses:
/// the transport tests take 1..59, the service and pipeline tests 100..230), then the rest of 1..230.
/// Domain 0, the vendors' default, is never chosen.
std::vector<std::uint32_t> domainCandidates();

}  // namespace daisy::tools
