#include "transport/pixel_buffer_pool.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace daisy::transport {
namespace {

std::vector<unsigned char> bufferOf(std::size_t capacity) {
  std::vector<unsigned char> v;
  v.reserve(capacity);
  v.assign(capacity / 2, 7);
  return v;
}

TEST(PixelBufferPool, TakeGivesBackTheStorageOfAGivenBufferEmptied) {
  PixelBufferPool pool;
  std::vector<unsigned char> buffer = bufferOf(1000);
  const unsigned char* storage = buffer.data();
  pool.give(std::move(buffer));
  EXPECT_EQ(pool.size(), 1u);
  std::vector<unsigned char> taken = pool.take(1000);
  EXPECT_EQ(taken.data(), storage);
  EXPECT_TRUE(taken.empty());
  EXPECT_GE(taken.capacity(), 1000u);
  EXPECT_EQ(pool.size(), 0u);
}

TEST(PixelBufferPool, TakeRefusesBuffersThatAreTooSmallAndPicksTheSmallestThatFits) {
  PixelBufferPool pool(3);
  pool.give(bufferOf(100));
  std::vector<unsigned char> large = bufferOf(5000);
  const unsigned char* large_storage = large.data();
  pool.give(std::move(large));
  std::vector<unsigned char> medium = bufferOf(2000);
  const unsigned char* medium_storage = medium.data();
  pool.give(std::move(medium));

  EXPECT_EQ(pool.take(10000).capacity(), 0u);  // nothing fits: no storage, nothing removed
  EXPECT_EQ(pool.size(), 3u);
  EXPECT_EQ(pool.take(1500).data(), medium_storage);
  EXPECT_EQ(pool.take(1500).data(), large_storage);
  EXPECT_EQ(pool.size(), 1u);
}

TEST(PixelBufferPool, KeepsAtMostItsCapacityDroppingTheSmallest) {
  PixelBufferPool pool(2);
  pool.give(bufferOf(300));
  pool.give(bufferOf(100));
  pool.give(bufferOf(200));
  EXPECT_EQ(pool.size(), 2u);
  EXPECT_GE(pool.take(300).capacity(), 300u);
  EXPECT_GE(pool.take(200).capacity(), 200u);  // 100 was dropped, 200 kept
  EXPECT_EQ(pool.size(), 0u);
}

TEST(PixelBufferPool, IgnoresBuffersWithoutStorage) {
  PixelBufferPool pool;
  pool.give(std::vector<unsigned char>());
  std::vector<unsigned char> moved_from = bufferOf(10);
  std::vector<unsigned char> elsewhere = std::move(moved_from);
  pool.give(std::move(moved_from));  // NOLINT(bugprone-use-after-move): a moved-from vector, as a callback leaves it
  EXPECT_EQ(pool.size(), 0u);
}

}  // namespace
}  // namespace daisy::transport
