#include "transport/heap_tuning.hpp"

#include <malloc.h>

#include <mutex>

namespace daisy::transport {

void keepLargeBlocksInHeap() {
  static std::once_flag once;
  std::call_once(once, [] {
    // 32 MiB is glibc's largest mmap threshold on 64-bit; a trim threshold above it keeps the
    // high-water mark of frames in flight mapped.
    mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
    mallopt(M_TRIM_THRESHOLD, 128 * 1024 * 1024);
  });
}

}  // namespace daisy::transport
