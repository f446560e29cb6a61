#pragma once
/// Whether Fast DDS's shared-memory transport fits on this host. Each participant maps a segment of
/// LargeSampleOptions::shm_segment_bytes in /dev/shm and writes all of it when it is created (the eight
/// participants of `daisy demo greenhouse` take 256.6 MiB of /dev/shm at once); where /dev/shm is smaller
/// (a container's default is 64 MB) the process dies of SIGBUS. Services start together and each sees the
/// free space before the others took theirs, so a participant uses shared memory only when /dev/shm has
/// room for the segments of kSegmentsPerHost participants; else it leaves shared memory out (UDP on
/// loopback between the host's processes instead) and says so once per process.

#include <cstdint>
#include <optional>
#include <string>

namespace daisy::transport {

/// Participants one host may run with shared memory: a vehicle's services and tools (the greenhouse
/// demo runs eight) with room to spare.
inline constexpr std::uint64_t kSegmentsPerHost = 16;

/// Free bytes of the file system holding `directory` (statvfs, unprivileged); nullopt if it cannot be
/// read (no /dev/shm).
std::optional<std::uint64_t> freeBytes(const std::string& directory);

/// Empty when `free_bytes` holds kSegmentsPerHost segments of `segment_bytes`, else why not, in one line
/// for a log ("/dev/shm: 64.0 MiB free, shared memory needs 512.0 MiB ..."). nullopt `free_bytes`: no
/// /dev/shm.
std::string sharedMemoryShortfall(const std::string& directory, std::optional<std::uint64_t> free_bytes,
                                  std::uint32_t segment_bytes);

}  // namespace daisy::transport
