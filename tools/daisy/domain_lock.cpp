#include "domain_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

namespace daisy::tools {

std::optional<DomainLock> DomainLock::tryLock(std::uint32_t domain, const std::string& dir) {
  const std::string path = dir + "/daisy-domain-" + std::to_string(domain) + ".lock";
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd < 0) return std::nullopt;
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    return std::nullopt;
  }
  // Who holds it, for a person looking at the file.
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) == 0) {
    [[maybe_unused]] ssize_t n = ::pwrite(fd, pid.data(), pid.size(), 0);
  }
  return DomainLock(domain, fd, path);
}

DomainLock::DomainLock(DomainLock&& other) noexcept
    : domain_(other.domain_), fd_(other.fd_), path_(std::move(other.path_)) {
  other.fd_ = -1;
}

DomainLock& DomainLock::operator=(DomainLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    domain_ = other.domain_;
    fd_ = other.fd_;
    path_ = std::move(other.path_);
    other.fd_ = -1;
  }
  return *this;
}

DomainLock::~DomainLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

std::vector<std::uint32_t> domainCandidates() {
  std::vector<std::uint32_t> out;
  out = {231, 232};
  for (std::uint32_t d = 60; d < 100; ++d) out.push_back(d);
  for (std::uint32_t d = 100; d <= 230; ++d) out.push_back(d);
  for (std::uint32_t d = 1; d < 60; ++d) out.push_back(d);
  return out;
}

}  // namespace daisy::tools
