// Service with a real DDS participant (label integration: Fast DDS 2.9 itself trips AddressSanitizer's
// new-delete-type-mismatch check when a reader is deleted, so this stays out of the sanitizer run).
#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <vector>

#include "runtime/service.hpp"

namespace daisy::runtime {
namespace {

std::optional<int> parseArgs(Service& service, std::vector<std::string> args) {
  args.insert(args.begin(), "daisy-test");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return service.parse(static_cast<int>(argv.size()), argv.data());
}

}  // namespace
}  // namespace daisy::runtime

namespace daisy::runtime {
namespace {

TEST(Service, WatchedReaderCountsOutliveTheReader) {
  Service service("watch", "test");
  EXPECT_EQ(parseArgs(service, {"--loopback", "--domain", "98"}), std::nullopt);
  auto participant = service.makeParticipant();
  {
    auto reader = participant.createReader<msg::Heartbeat>("daisy/test/runtime_watch");
    service.watchReader("test_topic", reader);
  }
  const auto snapshot = service.health().snapshot();  // the reader is gone; its counters are not
  ASSERT_EQ(snapshot.size(), 1u);
  EXPECT_EQ(snapshot[0].name, "received.test_topic");
  EXPECT_EQ(snapshot[0].value, 0u);
}

}  // namespace
}  // namespace daisy::runtime
