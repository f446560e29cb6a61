#include "transport/shared_memory_budget.hpp"

#include <sys/statvfs.h>

#include <cstdio>

namespace daisy::transport {

namespace {
std::string mebibytes(std::uint64_t bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f MiB", static_cast<double>(bytes) / (1024.0 * 1024.0));
  return text;
}
}  // namespace

std::optional<std::uint64_t> freeBytes(const std::string& directory) {
  struct statvfs fs {};
  if (::statvfs(directory.c_str(), &fs) != 0) return std::nullopt;
  return static_cast<std::uint64_t>(fs.f_bavail) * static_cast<std::uint64_t>(fs.f_frsize);
}

std::string sharedMemoryShortfall(const std::string& directory, std::optional<std::uint64_t> free_bytes,
                                  std::uint32_t segment_bytes) {
  const std::uint64_t needed = kSegmentsPerHost * segment_bytes;
  if (!free_bytes) return directory + ": cannot be read, shared memory needs " + mebibytes(needed);
  if (*free_bytes >= needed) return {};
  return directory + ": " + mebibytes(*free_bytes) + " free, shared memory needs " + mebibytes(needed) +
         " (" + std::to_string(kSegmentsPerHost) + " segments of " + mebibytes(segment_bytes) + ")";
}

}  // namespace daisy::transport
