// transport_bench: reliable ping-pong between two processes on loopback.
//
//   transport_bench --role pong --path daisy,raw --dds fastdds|cyclonedds --domain N
//   transport_bench --role ping --path daisy,raw --dds fastdds|cyclonedds --domain N --sizes 64,4096,...
//
// Each path of --path (daisy's API, the vendor's raw API) gets its own participant in both
// processes, all on domain N and each path on its own topics (so that Cyclone's paths share one
// domain object per process, as a process of one participant has it). The ping measures, per size
// and path, the round trip of one sample in flight on the latency topics (p50, p99; after a
// warm-up, see kWarmupRoundTrips, the measured round trips alternate between the paths in blocks),
// and the echo throughput of a burst on the throughput topics (samples per second that make the
// full round trip, at most about 4 MB in flight), and prints one JSON row per size and path. The
// pong echoes until the ping leaves.

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench_link.hpp"
#include "transport/heap_tuning.hpp"

namespace {

using namespace daisy::transport;
using namespace daisy::transport::bench;
using Clock = std::chrono::steady_clock;

/// Each size is measured after a warm-up of at least this many round trips and this long. After the
/// sample size grows, Cyclone's first 100-200 round trips of 300 KB-2.7 MB are 5-15x slower than its
/// steady state (up to 2.6 s at 2.7 MB here); ddsperf shows the same in its first second, and run.sh
/// reports ddsperf's fourth second. Fast DDS settles within a few round trips.
constexpr int kWarmupRoundTrips = 300;
constexpr Clock::duration kWarmupTime = std::chrono::seconds(1);
/// The measured round trips of each size are taken in this many blocks per path.
constexpr int kBlocks = 10;

/// Counts the replies of the throughput burst.
struct Mailbox {
  std::mutex mutex;
  std::condition_variable cv;
  std::uint64_t count = 0;
  void post() {
    {
      std::lock_guard<std::mutex> lock(mutex);
      ++count;
    }
    cv.notify_all();
  }
  bool waitCount(std::uint64_t n, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex);
    return cv.wait_for(lock, timeout, [&] { return count >= n; });
  }
};

/// Round trips measured as ddsperf measures them: the thread that receives a reply sends the next
/// ping at once (a hand-over to another thread would add its wake-up to every round trip).
class PingLoop {
 public:
  /// Starts round trips from sequence `first`: a warm-up of at least `warmup` round trips and at
  /// least `warmup_time`, then `count` measured ones; false if the first send failed.
  bool start(Link& link, std::uint64_t first, int warmup, Clock::duration warmup_time, int count) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      link_ = &link;
      expected_ = first;
      warmup_ = warmup;
      count_ = count;
      done_ = 0;
      rtt_us_.clear();
      rtt_us_.reserve(static_cast<std::size_t>(count));
      active_ = true;
      sent_at_ = Clock::now();
      warm_at_ = sent_at_ + warmup_time;
    }
    return link.send(Channel::kLatency, first);
  }
  /// The reply callback: true if the reply belonged to the loop.
  bool onReply(std::uint64_t seq) {
    std::uint64_t next = 0;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!active_ || seq != expected_) return false;
      const auto now = Clock::now();
      if (done_ >= warmup_ && now >= warm_at_) {
        rtt_us_.push_back(std::chrono::duration<double, std::micro>(now - sent_at_).count());
      }
      ++done_;
      if (static_cast<int>(rtt_us_.size()) == count_) {
        active_ = false;
        cv_.notify_all();
        return true;
      }
      next = ++expected_;
      sent_at_ = Clock::now();
    }
    if (!link_->send(Channel::kLatency, next)) {
      std::lock_guard<std::mutex> lock(mutex_);
      active_ = false;
      cv_.notify_all();
    }
    return true;
  }
  /// Waits until the loop ends; false on a lost round trip (no reply within `timeout` of the last).
  bool wait(std::chrono::milliseconds timeout, std::uint64_t& last_seq) {
    std::unique_lock<std::mutex> lock(mutex_);
    int seen = -1;
    while (active_) {
      seen = done_;
      if (!cv_.wait_for(lock, timeout, [&] { return !active_ || done_ != seen; })) break;
    }
    last_seq = expected_;
    const bool complete = !active_ && static_cast<int>(rtt_us_.size()) == count_;
    active_ = false;
    return complete;
  }
  std::vector<double> rtt_us() {
    std::lock_guard<std::mutex> lock(mutex_);
    return rtt_us_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  Link* link_ = nullptr;
  bool active_ = false;
  std::uint64_t expected_ = 0;
  int warmup_ = 0, count_ = 0, done_ = 0;
  Clock::time_point sent_at_;
  Clock::time_point warm_at_;
  std::vector<double> rtt_us_;
};

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5));
  return v[i];
}

std::unique_ptr<Link> makeLink(const std::string& path, const LinkConfig& config, OnReply on_reply) {
  if (path == "daisy") return makeDaisyLink(config, std::move(on_reply));
  if (config.backend == Backend::kFastDds) return makeRawFastDdsLink(config, std::move(on_reply));
  return makeRawCycloneDdsLink(config, std::move(on_reply));
}

bool waitMatched(const Link& link, std::chrono::seconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (!link.matched()) {
    if (Clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

/// The links of a process, one per path, closed in the reverse order of their making: with Cyclone
/// the first one made the domain object, and deleting it deletes every participant in it.
class Links {
 public:
  Links(const std::vector<std::string>& paths, LinkConfig config, const OnReply& on_reply) {
    for (const std::string& path : paths) {
      config.path = path;
      links_.push_back(makeLink(path, config, on_reply));
    }
  }
  ~Links() {
    while (!links_.empty()) links_.pop_back();
  }
  Links(const Links&) = delete;
  Links& operator=(const Links&) = delete;

  std::size_t size() const { return links_.size(); }
  Link& operator[](std::size_t i) const { return *links_[i]; }
  bool anyMatched() const {
    return std::any_of(links_.begin(), links_.end(), [](const auto& link) { return link->matched(); });
  }
  bool waitAllMatched(std::chrono::seconds timeout) const {
    return std::all_of(links_.begin(), links_.end(), [&](const auto& link) { return waitMatched(*link, timeout); });
  }

 private:
  std::vector<std::unique_ptr<Link>> links_;
};

int runPong(const std::vector<std::string>& paths, const LinkConfig& config, int timeout_s) {
  const Links links(paths, config, [](std::uint64_t) {});
  if (!links.waitAllMatched(std::chrono::seconds(timeout_s))) return 3;
  const auto deadline = Clock::now() + std::chrono::seconds(timeout_s);
  while (links.anyMatched() && Clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  return 0;
}

int runPing(const std::vector<std::string>& paths, const LinkConfig& config, const std::vector<std::size_t>& sizes,
            int timeout_s) {
  Mailbox mailbox;
  PingLoop loop;
  const Links links(paths, config, [&](std::uint64_t seq) {
    if (!loop.onReply(seq)) mailbox.post();
  });
  if (!links.waitAllMatched(std::chrono::seconds(timeout_s))) {
    std::fprintf(stderr, "transport_bench: no pong\n");
    return 3;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  std::uint64_t seq = 0;
  // Runs `count` round trips on `link` after the given warm-up; false (and a message) if one was lost.
  auto roundTrips = [&](Link& link, std::size_t size, int warmup, Clock::duration warmup_time, int count) {
    std::uint64_t last = 0;
    if (!loop.start(link, seq + 1, warmup, warmup_time, count) || !loop.wait(std::chrono::seconds(5), last)) {
      std::fprintf(stderr, "transport_bench: round trip %llu at size %zu lost or not sent\n",
                   static_cast<unsigned long long>(last), size);
      return false;
    }
    seq = last;
    return true;
  };
  for (const std::size_t size : sizes) {
    const int count = size <= 4096 ? 2000 : size <= 400000 ? 600 : size <= 1000000 ? 400 : 200;
    const int burst = size <= 4096 ? 4000 : size <= 400000 ? 200 : size <= 1000000 ? 100 : 50;
    for (std::size_t i = 0; i < links.size(); ++i) {
      links[i].resize(size);
      if (!roundTrips(links[i], size, kWarmupRoundTrips, kWarmupTime, 1)) return 4;
    }
    // The measured round trips alternate between the paths in blocks (order A B, B A, ...), so that
    // every path meets the same stretches of a shared machine.
    std::vector<std::vector<double>> rtt_us(links.size());
    for (int block = 0; block < kBlocks; ++block) {
      for (std::size_t j = 0; j < links.size(); ++j) {
        const std::size_t i = block % 2 == 0 ? j : links.size() - 1 - j;
        if (!roundTrips(links[i], size, 0, Clock::duration::zero(), count / kBlocks)) return 4;
        const std::vector<double> block_us = loop.rtt_us();
        rtt_us[i].insert(rtt_us[i].end(), block_us.begin(), block_us.end());
      }
    }
    for (std::size_t i = 0; i < links.size(); ++i) {
      Link& link = links[i];
      // Throughput: `burst` samples pipelined with at most `window` in flight (about 4 MB: an echo
      // that blocks on a full writer history would otherwise stall both sides); counts samples that
      // came all the way back. The throughput topics warm up as the latency ones do, with an
      // untimed burst of kWarmupRoundTrips samples.
      const std::uint64_t window = std::max<std::uint64_t>(2, std::min<std::uint64_t>(64, (4u << 20) / size));
      auto runBurst = [&](int n) {
        std::uint64_t base;
        {
          std::lock_guard<std::mutex> lock(mailbox.mutex);
          base = mailbox.count;
        }
        for (int k = 0; k < n; ++k) {
          if (static_cast<std::uint64_t>(k) >= window &&
              !mailbox.waitCount(base + static_cast<std::uint64_t>(k) - window + 1, std::chrono::seconds(10))) {
            return false;
          }
          link.send(Channel::kThroughput, ++seq);
        }
        return mailbox.waitCount(base + static_cast<std::uint64_t>(n), std::chrono::seconds(30));
      };
      const bool warmed = runBurst(kWarmupRoundTrips);
      const auto t0 = Clock::now();
      if (!warmed || !runBurst(burst)) {
        std::fprintf(stderr, "transport_bench: burst incomplete at size %zu\n", size);
        return 5;
      }
      const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
      std::printf("{\"backend\": \"%s\", \"path\": \"%s\", \"size\": %zu, \"p50_us\": %.1f, \"p99_us\": %.1f, "
                  "\"samples_per_s\": %.1f}\n",
                  std::string(backendName(config.backend)).c_str(), paths[i].c_str(), size,
                  percentile(rtt_us[i], 0.5), percentile(rtt_us[i], 0.99), burst / seconds);
      std::fflush(stdout);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // As every daisy Participant does: the raw paths get the same allocator, so the comparison is
  // of the API alone.
  daisy::transport::keepLargeBlocksInHeap();
  std::string role, path_list = "daisy";
  LinkConfig config;
  std::vector<std::size_t> sizes = {64, 4096, 307200, 921600, 2764800};
  int timeout_s = 120;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--role") role = v;
    else if (a == "--path") path_list = v;
    else if (a == "--dds") config.backend = parseBackend(v).value_or(Backend::kFastDds);
    else if (a == "--domain") config.domain = static_cast<std::uint32_t>(std::stoul(v));
    else if (a == "--timeout-s") timeout_s = std::stoi(v);
    else if (a == "--sizes") {
      sizes.clear();
      std::stringstream ss(v);
      for (std::string item; std::getline(ss, item, ',');) sizes.push_back(std::stoul(item));
    }
  }
  std::vector<std::string> paths;
  {
    std::stringstream ss(path_list);
    for (std::string item; std::getline(ss, item, ',');) paths.push_back(item);
  }
  const bool paths_ok = !paths.empty() && std::all_of(paths.begin(), paths.end(), [&](const std::string& p) {
    return (p == "daisy" || p == "raw") && std::count(paths.begin(), paths.end(), p) == 1;
  });
  if ((role != "ping" && role != "pong") || !paths_ok) {
    std::fprintf(stderr, "usage: transport_bench --role ping|pong --path daisy|raw[,daisy|raw...] "
                         "--dds fastdds|cyclonedds --domain N [--sizes a,b]\n");
    return 64;
  }
  alarm(static_cast<unsigned>(timeout_s + 30));
  config.pong = role == "pong";
  try {
    return config.pong ? runPong(paths, config, timeout_s) : runPing(paths, config, sizes, timeout_s);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "transport_bench: %s\n", e.what());
    return 70;
  }
}
