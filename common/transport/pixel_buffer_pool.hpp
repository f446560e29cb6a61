#pragma once
/// A few spare image pixel buffers of one participant. A writer hands back the buffer of an image
/// moved into it once the vendor has serialized it; a reader decodes the next image into a spare
/// buffer instead of a fresh allocation, and hands back the buffer of an image its callback left in
/// place. A service that forwards or only reads frames then cycles through the same, cache-warm
/// buffers, as a raw vendor reader that reuses its sample does (at 2,764,800 B a copy into a fresh
/// buffer cost about 30 us more per hop here).

#include <cstddef>
#include <mutex>
#include <vector>

namespace daisy::transport {

class PixelBufferPool {
 public:
  /// At most `capacity` buffers are kept; beyond that the smallest is freed.
  explicit PixelBufferPool(std::size_t capacity = 2) : capacity_(capacity) {}

  /// An empty vector that can hold `bytes` without allocating, if a spare one can; else an empty
  /// vector without storage.
  std::vector<unsigned char> take(std::size_t bytes);
  /// Keeps `buffer`'s storage for a later take(); its contents are discarded.
  void give(std::vector<unsigned char>&& buffer);
  std::size_t size() const;

 private:
  std::size_t capacity_;
  mutable std::mutex mutex_;
  std::vector<std::vector<unsigned char>> spare_;
};

}  // namespace daisy::transport
