#include "transport/participant.hpp"

#include "transport/heap_tuning.hpp"
#include "transport/shared_memory_budget.hpp"

#include <mutex>

namespace daisy::transport {

namespace detail {
bool waitUntil(const std::function<bool()>& condition, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!condition()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}
}  // namespace detail

namespace {
/// The options with shared memory left out when /dev/shm cannot hold it (shared_memory_budget.hpp),
/// logged once per process.
ParticipantOptions withSharedMemoryThatFits(ParticipantOptions options) {
  if (options.backend != Backend::kFastDds || !options.shared_memory) return options;
  const std::string directory = "/dev/shm";
  const std::string shortfall =
      sharedMemoryShortfall(directory, freeBytes(directory), options.large.shm_segment_bytes);
  if (shortfall.empty()) return options;
  options.shared_memory = false;
  static std::once_flag logged;
  std::call_once(logged, [&] {
    std::fprintf(stderr, "daisy transport: Fast DDS without shared memory (UDP only): %s\n", shortfall.c_str());
  });
  return options;
}
}  // namespace

Participant::Participant(const ParticipantOptions& requested) : options_(withSharedMemoryThatFits(requested)) {
  const ParticipantOptions& options = options_;
  if (const std::string problem = options.validate(); !problem.empty()) {
    throw TransportError("participant options: " + problem);
  }
  keepLargeBlocksInHeap();
  switch (options.backend) {
    case Backend::kFastDds:
#ifdef DAISY_HAVE_FASTDDS
      backend_ = detail::createFastDdsParticipant(options);
#endif
      break;
    case Backend::kCycloneDds:
#ifdef DAISY_HAVE_CYCLONEDDS
      backend_ = detail::createCycloneDdsParticipant(options);
#endif
      break;
  }
  if (!backend_) throw TransportError("participant: backend not built");
}

}  // namespace daisy::transport
