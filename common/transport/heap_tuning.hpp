#pragma once
/// Keeps freed image-sized blocks in the process heap. By default glibc serves every block above its
/// mmap threshold (128 KiB, rising only after such a block is freed) with a fresh mapping and trims
/// freed memory back to the kernel, so each 2.7 MB frame a writer serializes or a reader decodes
/// faults in ~675 new pages: writes of 720p RGB took 17-41 ms instead of 1-5 ms for the first ten
/// frames, and the backlog then left as one burst that overflowed the reader's socket buffer.

namespace daisy::transport {

/// Raises glibc's mmap and trim thresholds once per process (later calls do nothing). Every
/// Participant calls it; so does the transport benchmark for its raw-vendor paths.
void keepLargeBlocksInHeap();

}  // namespace daisy::transport
