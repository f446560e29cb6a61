#include "transport/pixel_buffer_pool.hpp"

#include <algorithm>
#include <utility>

namespace daisy::transport {

std::vector<unsigned char> PixelBufferPool::take(std::size_t bytes) {
  std::lock_guard<std::mutex> lock(mutex_);
  // The smallest spare that fits, so that a large one stays for a large image.
  auto best = spare_.end();
  for (auto it = spare_.begin(); it != spare_.end(); ++it) {
    if (it->capacity() >= bytes && (best == spare_.end() || it->capacity() < best->capacity())) best = it;
  }
  if (best == spare_.end()) return {};
  std::vector<unsigned char> out = std::move(*best);  // emptied by give()
  spare_.erase(best);
  return out;
}

void PixelBufferPool::give(std::vector<unsigned char>&& buffer) {
  if (buffer.capacity() == 0 || capacity_ == 0) return;
  std::vector<unsigned char> kept = std::move(buffer);
  buffer = {};
  kept.clear();
  std::lock_guard<std::mutex> lock(mutex_);
  spare_.push_back(std::move(kept));
  if (spare_.size() > capacity_) {
    spare_.erase(std::min_element(spare_.begin(), spare_.end(),
                                  [](const auto& a, const auto& b) { return a.capacity() < b.capacity(); }));
  }
}

std::size_t PixelBufferPool::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return spare_.size();
}

}  // namespace daisy::transport
