// `daisy health`'s verdict from two heartbeats of one service instance.
#include "health_check.hpp"

#include <gtest/gtest.h>

namespace daisy::tools {
namespace {

msg::Heartbeat beat(std::int64_t stamp_ns, std::vector<msg::Counter> counters,
                    msg::ServiceState state = msg::ServiceState::kRunning, std::string detail = {}) {
  msg::Heartbeat b;
  b.service_name = "fusion/wmr1";
  b.instance_id = 7;
  b.stamp_ns = stamp_ns;
  b.state = state;
  b.detail = std::move(detail);
  b.counters = std::move(counters);
  return b;
}

constexpr std::int64_t kT0 = 1'000'000'000, kT1 = 3'000'000'000;

TEST(HealthCheck, WorkingWhenItTakesInputOrPublishes) {
  const auto v = judgeHealth(beat(kT0, {{"processed.poses", 10}, {"dropped.stale", 1}}),
                             beat(kT1, {{"processed.poses", 70}, {"dropped.stale", 2}}));
  EXPECT_TRUE(v.healthy) << v.reason;
  EXPECT_EQ(v.reason, "fusion/wmr1: working (processed.poses +60 in 2.0 s)");
  // A counter that appears between the two counts from zero; published.* and accepted.* count too.
  EXPECT_TRUE(judgeHealth(beat(kT0, {}), beat(kT1, {{"published.truth", 5}})).healthy);
  EXPECT_TRUE(judgeHealth(beat(kT0, {{"accepted.features", 3}}), beat(kT1, {{"accepted.features", 4}})).healthy);
}

TEST(HealthCheck, NotWorkingWithoutProgress) {
  const auto v = judgeHealth(beat(kT0, {{"processed.poses", 70}, {"time_us.fusion_total", 5}}),
                             beat(kT1, {{"processed.poses", 70}, {"time_us.fusion_total", 9}}));
  EXPECT_FALSE(v.healthy);
  EXPECT_EQ(v.reason, "fusion/wmr1: took no input and published nothing in 2.0 s");
}

TEST(HealthCheck, NotWorkingWhenItDropsMoreThanItTakes) {
  const auto v = judgeHealth(beat(kT0, {{"processed.poses", 0}, {"dropped.future_stamp", 0}}),
                             beat(kT1, {{"processed.poses", 2}, {"dropped.future_stamp", 50}}));
  EXPECT_FALSE(v.healthy);
  EXPECT_EQ(v.reason, "fusion/wmr1: dropped more than it took in 2.0 s (dropped.future_stamp +50)");
}

TEST(HealthCheck, TheServicesOwnStateComesFirst) {
  const std::vector<msg::Counter> busy = {{"processed.poses", 100}};
  EXPECT_EQ(judgeHealth(beat(kT0, {}), beat(kT1, busy, msg::ServiceState::kDegraded, "camera unreadable")).reason,
            "fusion/wmr1: degraded: camera unreadable");
  EXPECT_FALSE(judgeHealth(beat(kT0, {}), beat(kT1, busy, msg::ServiceState::kStarting)).healthy);
  EXPECT_FALSE(judgeHealth(beat(kT0, {}), beat(kT1, busy, msg::ServiceState::kStopping)).healthy);
}

}  // namespace
}  // namespace daisy::tools
