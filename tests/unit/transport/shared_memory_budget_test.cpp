// When Fast DDS leaves shared memory out: /dev/shm must hold kSegmentsPerHost segments.

#include "transport/shared_memory_budget.hpp"

#include <gtest/gtest.h>

namespace daisy::transport {
namespace {

constexpr std::uint32_t kSegment = 32u * 1024u * 1024u;
constexpr std::uint64_t kMiB = 1024u * 1024u;

TEST(SharedMemoryBudget, AContainersDefaultDevShmIsTooSmall) {
  const std::string why = sharedMemoryShortfall("/dev/shm", 64 * kMiB, kSegment);
  EXPECT_NE(why.find("/dev/shm: 64.0 MiB free"), std::string::npos) << why;
  EXPECT_NE(why.find("needs 512.0 MiB"), std::string::npos) << why;
}

TEST(SharedMemoryBudget, RoomForEverySegmentIsEnough) {
  EXPECT_EQ(sharedMemoryShortfall("/dev/shm", kSegmentsPerHost * kSegment, kSegment), "");
  EXPECT_NE(sharedMemoryShortfall("/dev/shm", kSegmentsPerHost * kSegment - 1, kSegment), "");
  // Smaller segments need less.
  EXPECT_EQ(sharedMemoryShortfall("/dev/shm", 64 * kMiB, 4 * kMiB), "");
}

TEST(SharedMemoryBudget, NoDevShmIsSaid) {
  EXPECT_NE(sharedMemoryShortfall("/dev/shm", std::nullopt, kSegment).find("cannot be read"),
            std::string::npos);
  EXPECT_FALSE(freeBytes("/no/such/directory").has_value());
  EXPECT_TRUE(freeBytes("/").has_value());
}

}  // namespace
}  // namespace daisy::transport
