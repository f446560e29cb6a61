// transport_peer: one side of the interop tests, in its own process, through daisy's API.
//
//   transport_peer --role writer|reader --dds fastdds|cyclonedds --domain N --scenario live|late
//                  [--instances K] [--timeout-s S] [--interface IP] [--peer IP] [--multicast]
//                  [--discovery-server IP:PORT] [--no-shm] [--readers K]
//
// live: the reader announces itself on daisy/test/ready once every reader matched; the writer then
//       writes K keyed instances of every type, disposes instance 0 and unregisters instance 1.
//       The reader checks each sample field by field and that it saw the dispose and the unregister.
// late: the writer writes revisions 1..3 of K instances of every type on TRANSIENT_LOCAL topics and
//       prints READY; a reader started afterwards must get exactly revision 3 of every instance.
// images: the writer streams --frames RGB images of --width x --height at --rate-hz with the
//       sensor-data QoS (best effort); the reader checks every frame's size and content and
//       prints "RESULT images received R of N" (exit 0 only if R == N: no loss). With --readers K
//       the reader process holds K readers of the stream, on two participants; R is the fewest
//       any of them received intact.
// commands: the writer streams --frames VelocityCommand samples at --rate-hz with the control QoS
//       (reliable, keep last 32), each stamped with the wall clock when written; the reader prints
//       "RESULT commands received R of N, delay p50 A ms max B ms" (write to receipt, one clock:
//       namespaces share it) and exits 0 only if R == N.
// The reader prints "RESULT <type> ok|FAIL <why>" per type and exits 0 only if all are ok.

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "image_frames.hpp"
#include "test_samples.hpp"
#include "transport/participant.hpp"

namespace {

using namespace daisy::transport;
using daisy::transport::testing::keyOf;
using daisy::transport::testing::makeSample;
using daisy::transport::testing::revisionOfStamp;
using daisy::transport::testing::fillFrame;
using daisy::transport::testing::FrameTally;
using daisy::transport::testing::kImageTopic;
using Clock = std::chrono::steady_clock;
namespace msg = daisy::msg;

struct Args {
  std::string role;
  Backend backend = Backend::kFastDds;
  std::uint32_t domain = 0;
  std::string scenario = "live";
  std::uint64_t instances = 3;
  int timeout_s = 40;
  std::uint32_t width = 640;
  std::uint32_t height = 480;
  std::uint64_t frames = 60;
  double rate_hz = 30.0;
  int readers = 1;
  ParticipantOptions options;
};

std::string shortName(const char* type_name) { return std::string(type_name).substr(std::strlen("daisy::")); }

Qos scenarioQos(const std::string& scenario) {
  if (scenario == "late") return qosProfile(QosProfile::kMap);
  Qos qos = qosProfile(QosProfile::kState);
  qos.depth = 16;
  return qos;
}

template <class T>
std::string topicOf() {
  return "daisy/test/" + shortName(MessageTraits<T>::kTypeName);
}

// ---- writer side --------------------------------------------------------------------------------

class AnyWriter {
 public:
  virtual ~AnyWriter() = default;
  virtual int matched() const = 0;
  virtual bool writeLive(std::uint64_t instances) = 0;
  virtual bool writeLate(std::uint64_t instances) = 0;
};

template <class T>
class TypedWriter final : public AnyWriter {
 public:
  TypedWriter(Participant& p, const Qos& qos) : writer_(p.createWriter<T>(topicOf<T>(), qos)) {}
  int matched() const override { return writer_.matchedReaders(); }
  bool writeLive(std::uint64_t instances) override {
    bool ok = true;
    for (std::uint64_t k = 0; k < instances; ++k) ok = writer_.write(makeSample<T>(k, 1)) && ok;
    if (MessageTraits<T>::kKeyCount > 0) {
      ok = writer_.dispose(makeSample<T>(0, 1)) && ok;
      ok = writer_.unregisterInstance(makeSample<T>(1, 1)) && ok;
    }
    return ok;
  }
  bool writeLate(std::uint64_t instances) override {
    bool ok = true;
    for (std::uint64_t revision = 1; revision <= 3; ++revision) {
      for (std::uint64_t k = 0; k < instances; ++k) ok = writer_.write(makeSample<T>(k, revision)) && ok;
    }
    return ok;
  }

 private:
  Writer<T> writer_;
};

template <class... Ts>
std::vector<std::unique_ptr<AnyWriter>> makeWriters(Participant& p, const Qos& qos) {
  std::vector<std::unique_ptr<AnyWriter>> out;
  (out.push_back(std::make_unique<TypedWriter<Ts>>(p, qos)), ...);
  return out;
}

bool waitAll(const std::function<bool()>& condition, Clock::time_point deadline) {
  while (!condition()) {
    if (Clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

int runWriter(const Args& args) {
  Participant participant(args.options);
  auto writers = makeWriters<msg::Image, msg::CameraInfo, msg::FrameFeatures, msg::HomographyEstimate,
                             msg::VehiclePose, msg::Odometry, msg::TargetEstimate, msg::UavHomography, msg::UavError, msg::VelocityCommand, msg::SimTruth,
                             msg::Heartbeat>(participant, scenarioQos(args.scenario));
  const auto deadline = Clock::now() + std::chrono::seconds(args.timeout_s);
  auto all_matched = [&] {
    for (auto& w : writers) if (w->matched() < 1) return false;
    return true;
  };
  auto none_matched = [&] {
    for (auto& w : writers) if (w->matched() > 0) return false;
    return true;
  };
  if (args.scenario == "late") {
    bool ok = true;
    for (auto& w : writers) ok = w->writeLate(args.instances) && ok;
    if (!ok) {
      std::printf("WRITE FAILED\n");
      return 2;
    }
    std::printf("READY\n");
    std::fflush(stdout);
    if (!waitAll(all_matched, deadline)) {
      std::printf("TIMEOUT waiting for the late reader\n");
      return 3;
    }
    waitAll(none_matched, deadline);
    return 0;
  }
  // live: wait for the reader's announcement, so both sides matched before anything is written.
  auto ready = participant.createReader<msg::Heartbeat>("daisy/test/ready", {}, qosProfile(QosProfile::kMap));
  if (!waitAll(all_matched, deadline) || !ready.waitForSample(std::chrono::seconds(args.timeout_s))) {
    std::printf("TIMEOUT waiting for the reader\n");
    return 3;
  }
  bool ok = true;
  for (auto& w : writers) ok = w->writeLive(args.instances) && ok;
  std::printf(ok ? "WRITTEN\n" : "WRITE FAILED\n");
  std::fflush(stdout);
  waitAll(none_matched, deadline);  // the reader leaves when it has checked everything
  return ok ? 0 : 2;
}

// ---- reader side --------------------------------------------------------------------------------

class AnyReader {
 public:
  virtual ~AnyReader() = default;
  virtual int matched() const = 0;
  /// Empty when everything expected arrived and nothing unexpected did; else what is wrong.
  virtual std::string problems() const = 0;
  virtual std::string name() const = 0;
};

template <class T>
class TypedReader final : public AnyReader {
 public:
  TypedReader(Participant& p, const Qos& qos, std::string scenario, std::uint64_t instances)
      : scenario_(std::move(scenario)), instances_(instances) {
    reader_ = std::make_unique<Reader<T>>(p.createReader<T>(
        topicOf<T>(), [this](Sample<T>&& s) { onSample(std::move(s)); }, qos));
  }
  int matched() const override { return reader_->matchedWriters(); }
  std::string name() const override { return shortName(MessageTraits<T>::kTypeName); }

  std::string problems() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    std::ostringstream why;
    if (!unexpected_.empty()) why << unexpected_ << "; ";
    const bool keyed = MessageTraits<T>::kKeyCount > 0;
    if (scenario_ == "live") {
      for (std::uint64_t k = 0; k < instances_; ++k) {
        if (valid_.count(k) == 0) why << "instance " << k << " missing; ";
      }
      if (keyed && disposed_.count(0) == 0) why << "dispose of instance 0 not seen; ";
      if (keyed && no_writers_.count(1) == 0) why << "unregister of instance 1 not seen; ";
    } else if (keyed) {
      for (std::uint64_t k = 0; k < instances_; ++k) {
        if (valid_.count(k) == 0) why << "instance " << k << " missing; ";
      }
    } else if (valid_.count(instances_ - 1) == 0 || valid_.size() != 1) {
      why << "expected only the last image, got " << valid_.size() << " images; ";
    }
    return why.str();
  }

 private:
  void onSample(Sample<T>&& s) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::uint64_t key = keyOf(s.data);
    if (s.info.instance_state == InstanceState::kDisposed) disposed_.insert(key);
    if (s.info.instance_state == InstanceState::kNoWriters) no_writers_.insert(key);
    if (!s.info.valid_data) return;
    const std::uint64_t revision = revisionOfStamp(s.data.stamp_ns);
    const std::uint64_t expected_revision = scenario_ == "live" ? 1 : 3;
    if (revision != expected_revision) {
      unexpected_ += "revision " + std::to_string(revision) + " of instance " + std::to_string(key) + " arrived";
      return;
    }
    if (!(s.data == makeSample<T>(key, revision))) {
      unexpected_ += "instance " + std::to_string(key) + " differs field by field";
      return;
    }
    if (!valid_.insert(key).second) unexpected_ += "instance " + std::to_string(key) + " twice";
  }

  std::string scenario_;
  std::uint64_t instances_;
  mutable std::mutex mutex_;
  std::set<std::uint64_t> valid_, disposed_, no_writers_;
  std::string unexpected_;
  std::unique_ptr<Reader<T>> reader_;  // last: destroyed first, before the state it calls into
};

template <class... Ts>
std::vector<std::unique_ptr<AnyReader>> makeReaders(Participant& p, const Args& args) {
  std::vector<std::unique_ptr<AnyReader>> out;
  (out.push_back(std::make_unique<TypedReader<Ts>>(p, scenarioQos(args.scenario), args.scenario, args.instances)),
   ...);
  return out;
}

int runReader(const Args& args) {
  Participant participant(args.options);
  auto readers = makeReaders<msg::Image, msg::CameraInfo, msg::FrameFeatures, msg::HomographyEstimate,
                             msg::VehiclePose, msg::Odometry, msg::TargetEstimate, msg::UavHomography, msg::UavError, msg::VelocityCommand, msg::SimTruth,
                             msg::Heartbeat>(participant, args);
  const auto deadline = Clock::now() + std::chrono::seconds(args.timeout_s);
  std::unique_ptr<Writer<msg::Heartbeat>> ready;
  if (args.scenario == "live") {
    ready = std::make_unique<Writer<msg::Heartbeat>>(
        participant.createWriter<msg::Heartbeat>("daisy/test/ready", qosProfile(QosProfile::kMap)));
    waitAll([&] {
      for (auto& r : readers) if (r->matched() < 1) return false;
      return true;
    }, deadline);
    msg::Heartbeat hello = makeSample<msg::Heartbeat>(99, 1);
    ready->write(hello);
  }
  waitAll([&] {
    for (auto& r : readers) if (!r->problems().empty()) return false;
    return true;
  }, deadline);
  // Linger briefly: a duplicate or a stale revision arriving late is a failure too.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  int failures = 0;
  for (auto& r : readers) {
    const std::string why = r->problems();
    std::printf("RESULT %s %s%s\n", r->name().c_str(), why.empty() ? "ok" : "FAIL ", why.c_str());
    failures += why.empty() ? 0 : 1;
  }
  std::fflush(stdout);
  return failures == 0 ? 0 : 1;
}


// ---- image stream ---------------------------------------------------------------------------------

/// The writer side of a paced stream: waits until the reader matched and announced it is ready,
/// calls write_one(seq) for seq 1..--frames at --rate-hz (false counts as a write failure), reports
/// "WRITTEN <frames> <what>, <failures> write failures", and stays until the reader left.
template <class T, class WriteOne>
int writePacedStream(Participant& participant, const Writer<T>& writer, const Args& args, const char* what,
                     WriteOne write_one) {
  auto ready = participant.createReader<msg::Heartbeat>("daisy/test/ready", {}, qosProfile(QosProfile::kMap));
  const auto deadline = Clock::now() + std::chrono::seconds(args.timeout_s);
  if (!waitAll([&] { return writer.matchedReaders() >= 1; }, deadline) ||
      !ready.waitForSample(std::chrono::seconds(args.timeout_s))) {
    std::printf("TIMEOUT waiting for the reader\n");
    return 3;
  }
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / args.rate_hz));
  if (const char* w = std::getenv("DAISY_TEST_WARMUP_MS")) std::this_thread::sleep_for(std::chrono::milliseconds(std::atoi(w)));
  auto next = Clock::now();
  std::uint64_t failed = 0;
  for (std::uint64_t seq = 1; seq <= args.frames; ++seq) {
    std::this_thread::sleep_until(next);
    if (!write_one(seq)) ++failed;
    next += period;
  }
  std::printf("WRITTEN %llu %s, %llu write failures\n", static_cast<unsigned long long>(args.frames), what,
              static_cast<unsigned long long>(failed));
  std::fflush(stdout);
  waitAll([&] { return writer.matchedReaders() == 0; }, deadline);
  return failed == 0 ? 0 : 2;
}

/// The reader side's announcement that it is ready, once `reader` matched a writer; the returned
/// writer must live as long as the stream.
template <class T>
Writer<msg::Heartbeat> announceReady(Participant& participant, const Reader<T>& reader, Clock::time_point deadline) {
  auto ready = participant.createWriter<msg::Heartbeat>("daisy/test/ready", qosProfile(QosProfile::kMap));
  waitAll([&] { return reader.matchedWriters() >= 1; }, deadline);
  ready.write(makeSample<msg::Heartbeat>(99, 1));
  return ready;
}

/// Prints "MISSING s1 s2 ..." for the sequence numbers 1..frames that `received` does not hold.
template <class Container>
void printMissing(std::uint64_t frames, const Container& received) {
  std::string missing;
  for (std::uint64_t seq = 1; seq <= frames; ++seq) {
    if (received.count(seq) == 0) missing += " " + std::to_string(seq);
  }
  if (!missing.empty()) std::printf("MISSING%s\n", missing.c_str());
}

int runImageWriter(const Args& args) {
  Participant participant(args.options);
  auto writer = participant.createWriter<msg::Image>(kImageTopic, defaultQos<msg::Image>());
  return writePacedStream(participant, writer, args, "frames", [&](std::uint64_t seq) {
    msg::Image image;
    fillFrame(image, seq, args.width, args.height);
    return writer.write(std::move(image));
  });
}

int runImageReader(const Args& args) {
  // Readers alternate between two participants, so that some share one and some do not.
  Participant first(args.options);
  std::unique_ptr<Participant> second;
  if (args.readers > 1) second = std::make_unique<Participant>(args.options);
  std::mutex mutex;
  std::vector<FrameTally> tallies(static_cast<std::size_t>(args.readers));
  std::vector<Reader<msg::Image>> readers;
  for (int i = 0; i < args.readers; ++i) {
    Participant& participant = i % 2 == 0 ? first : *second;
    readers.push_back(participant.createReader<msg::Image>(
        kImageTopic,
        [&, i](Sample<msg::Image>&& s) {
          if (!s.info.valid_data) return;
          std::lock_guard<std::mutex> lock(mutex);
          tallies[static_cast<std::size_t>(i)].record(s.data, args.width, args.height);
        },
        defaultQos<msg::Image>()));
  }
  const auto deadline = Clock::now() + std::chrono::seconds(args.timeout_s);
  for (const auto& reader : readers) waitAll([&] { return reader.matchedWriters() >= 1; }, deadline);
  const auto ready = announceReady(first, readers.front(), deadline);
  auto fewest = [&] {
    std::size_t n = tallies.front().intact.size();
    for (const FrameTally& t : tallies) n = std::min(n, t.intact.size());
    return n;
  };
  waitAll([&] {
    std::lock_guard<std::mutex> lock(mutex);
    return fewest() >= args.frames;
  }, deadline);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::lock_guard<std::mutex> lock(mutex);
  std::uint64_t corrupt = 0, dropped = 0;
  for (std::size_t i = 0; i < readers.size(); ++i) {
    corrupt += tallies[i].corrupt;
    dropped += readers[i].stats().dropped;
  }
  std::printf("RESULT images received %zu of %llu, corrupt %llu, dropped by validation %llu\n", fewest(),
              static_cast<unsigned long long>(args.frames), static_cast<unsigned long long>(corrupt),
              static_cast<unsigned long long>(dropped));
  for (const FrameTally& t : tallies) printMissing(args.frames, t.intact);
  std::fflush(stdout);
  return fewest() == args.frames && corrupt == 0 && dropped == 0 ? 0 : 1;
}

// ---- command stream ---------------------------------------------------------------------------------

const char* const kCommandTopic = "daisy/test/commands";

std::int64_t wallClockNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

int runCommandWriter(const Args& args) {
  Participant participant(args.options);
  auto writer = participant.createWriter<msg::VelocityCommand>(kCommandTopic, qosProfile(QosProfile::kControl));
  return writePacedStream(participant, writer, args, "commands", [&](std::uint64_t seq) {
    msg::VelocityCommand command = makeSample<msg::VelocityCommand>(1, seq);
    command.linear_mps[0] = static_cast<double>(seq);
    command.stamp_ns = wallClockNs();
    return writer.write(command);
  });
}

int runCommandReader(const Args& args) {
  Participant participant(args.options);
  std::mutex mutex;
  std::map<std::uint64_t, double> delay_ms;  // by sequence number
  auto reader = participant.createReader<msg::VelocityCommand>(
      kCommandTopic,
      [&](Sample<msg::VelocityCommand>&& s) {
        if (!s.info.valid_data) return;
        const double delay = static_cast<double>(wallClockNs() - s.data.stamp_ns) / 1e6;
        std::lock_guard<std::mutex> lock(mutex);
        delay_ms.emplace(static_cast<std::uint64_t>(s.data.linear_mps[0]), delay);
      },
      qosProfile(QosProfile::kControl));
  const auto deadline = Clock::now() + std::chrono::seconds(args.timeout_s);
  const auto ready = announceReady(participant, reader, deadline);
  waitAll([&] {
    std::lock_guard<std::mutex> lock(mutex);
    return delay_ms.size() >= args.frames;
  }, deadline);
  std::lock_guard<std::mutex> lock(mutex);
  std::vector<double> delays;
  for (const auto& [seq, delay] : delay_ms) delays.push_back(delay);
  std::sort(delays.begin(), delays.end());
  std::printf("RESULT commands received %zu of %llu, delay p50 %.1f ms max %.1f ms\n", delay_ms.size(),
              static_cast<unsigned long long>(args.frames), delays.empty() ? 0.0 : delays[delays.size() / 2],
              delays.empty() ? 0.0 : delays.back());
  printMissing(args.frames, delay_ms);
  std::fflush(stdout);
  return delay_ms.size() == args.frames ? 0 : 1;
}

bool parse(int argc, char** argv, Args& args) {
  std::vector<std::string> interfaces, peers;
  bool multicast = false;
  std::string discovery_server;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--role") args.role = next();
    else if (a == "--dds") {
      auto b = parseBackend(next());
      if (!b) return false;
      args.backend = *b;
    } else if (a == "--domain") args.domain = static_cast<std::uint32_t>(std::stoul(next()));
    else if (a == "--scenario") args.scenario = next();
    else if (a == "--instances") args.instances = std::stoull(next());
    else if (a == "--timeout-s") args.timeout_s = std::stoi(next());
    else if (a == "--width") args.width = static_cast<std::uint32_t>(std::stoul(next()));
    else if (a == "--height") args.height = static_cast<std::uint32_t>(std::stoul(next()));
    else if (a == "--frames") args.frames = std::stoull(next());
    else if (a == "--rate-hz") args.rate_hz = std::stod(next());
    else if (a == "--readers") args.readers = std::stoi(next());
    else if (a == "--interface") interfaces.push_back(next());
    else if (a == "--peer") peers.push_back(next());
    else if (a == "--multicast") multicast = true;
    else if (a == "--no-shm") args.options.shared_memory = false;
    else if (a == "--discovery-server") discovery_server = next();
    else return false;
  }
  const bool shared_memory = args.options.shared_memory;
  args.options = ParticipantOptions::loopback(args.backend, args.domain);
  args.options.shared_memory = shared_memory;
  if (!interfaces.empty() || multicast || !discovery_server.empty()) {
    args.options.interfaces = interfaces;
    args.options.peers = peers;
    args.options.multicast = multicast;
    args.options.discovery_server = discovery_server;
  }
  args.options.name = "transport_peer-" + args.role;
  return (args.role == "writer" || args.role == "reader") && (args.scenario == "live" || args.scenario == "late" || args.scenario == "images" ||
          args.scenario == "commands") &&
         args.instances >= 2 && args.readers >= 1;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (!parse(argc, argv, args)) {
    std::fprintf(stderr, "usage: transport_peer --role writer|reader --dds fastdds|cyclonedds --domain N "
                         "--scenario live|late|images|commands [--instances K>=2] [--timeout-s S] "
                         "[--width W --height H --frames N --rate-hz R] [--readers K]\n");
    return 64;
  }
  alarm(static_cast<unsigned>(args.timeout_s + 20));  // never outlive a test that lost track of us
  try {
    if (args.scenario == "images") return args.role == "writer" ? runImageWriter(args) : runImageReader(args);
    if (args.scenario == "commands") return args.role == "writer" ? runCommandWriter(args) : runCommandReader(args);
    return args.role == "writer" ? runWriter(args) : runReader(args);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "transport_peer: %s\n", e.what());
    return 70;
  }
}
