#include "domain_lock.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <set>
#include <unistd.h>

namespace daisy::tools {
namespace {

TEST(DomainLock, SecondClaimFailsUntilTheFirstIsReleased) {
  char dir[] = "/tmp/daisy-domain-lock-test-XXXXXX";
  ASSERT_NE(::mkdtemp(dir), nullptr);
  {
    auto first = DomainLock::tryLock(165, dir);
    ASSERT_TRUE(first);
    EXPECT_EQ(first->domain(), 165u);
    EXPECT_EQ(first->path(), std::string(dir) + "/daisy-domain-165.lock");
    EXPECT_FALSE(DomainLock::tryLock(165, dir)) << "flock is per open file: a second claim must fail";
    EXPECT_TRUE(DomainLock::tryLock(166, dir));
    DomainLock moved = std::move(*first);
    first.reset();
    EXPECT_FALSE(DomainLock::tryLock(165, dir)) << "the moved-to lock still holds it";
  }
  EXPECT_TRUE(DomainLock::tryLock(165, dir));
  std::remove((std::string(dir) + "/daisy-domain-165.lock").c_str());
  std::remove((std::string(dir) + "/daisy-domain-166.lock").c_str());
  ::rmdir(dir);
}

TEST(DomainLock, FailsWhereNoLockFileCanBeMade) { EXPECT_FALSE(DomainLock::tryLock(1, "/nonexistent-dir")); }

TEST(DomainLock, CandidatesAreDistinctValidAndAvoidDomainZero) {
  const auto candidates = domainCandidates();
  EXPECT_EQ(candidates.front(), 231u);
  const std::set<std::uint32_t> unique(candidates.begin(), candidates.end());
  EXPECT_EQ(unique.size(), candidates.size());
  EXPECT_EQ(unique.count(0), 0u);
  EXPECT_EQ(*unique.rbegin(), 232u);
  EXPECT_EQ(candidates.size(), 232u);
}

}  // namespace
}  // namespace daisy::tools
