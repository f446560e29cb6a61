#include "transport/participant.hpp"

#include "transport/heap_tuning.hpp"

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

Participant::Participant(const ParticipantOptions& options) : options_(options) {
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
