#include "inspect.hpp"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "health_check.hpp"
#include "map_view.hpp"
#include "message_json.hpp"
#include "runtime/localization_messages.hpp"
#include "transport/participant.hpp"

namespace daisy::tools {
namespace {

using Clock = std::chrono::steady_clock;

transport::ParticipantOptions participantOptions(const InspectOptions& options, const char* name) {
  const transport::Backend backend = *transport::parseBackend(options.dds);
  return runtime::participantOptionsFor(backend, options.domain, name, options.network);
}

/// A reader that only counts, type-erased.
struct CountedTopic {
  std::string topic;
  std::string type;
  Clock::time_point since;
  std::shared_ptr<std::atomic<std::uint64_t>> samples = std::make_shared<std::atomic<std::uint64_t>>(0);
  std::function<int()> matched_writers;
  std::shared_ptr<void> reader;  // keeps the Reader<T> alive
};

template <class T>
CountedTopic countTopic(transport::Participant& participant, const std::string& topic, const std::string& type,
                        std::function<void(const T&)> also = {}) {
  CountedTopic counted;
  counted.topic = topic;
  counted.type = type;
  counted.since = Clock::now();
  auto samples = counted.samples;
  auto reader = std::make_shared<transport::Reader<T>>(participant.createReader<T>(
      topic, [samples, also](transport::Sample<T>&& s) {
        if (!s.info.valid_data) return;
        samples->fetch_add(1);
        if (also) also(s.data);
      }));
  counted.matched_writers = [reader] { return reader->matchedWriters(); };
  counted.reader = reader;
  return counted;
}

template <class T>
int echoTopic(const InspectOptions& options, runtime::StopSignal& stop) {
  transport::Participant participant(participantOptions(options, "daisy-echo"));
  std::mutex out_mutex;
  std::atomic<std::uint64_t> printed{0};
  auto reader = participant.createReader<T>(options.topic, [&](transport::Sample<T>&& s) {
    if (!s.info.valid_data) return;
    std::lock_guard<std::mutex> lock(out_mutex);
    if (options.count > 0 && printed.load() >= options.count) return;
    std::cout << toJson(s.data).dump() << "\n" << std::flush;
    if (options.count > 0 && printed.fetch_add(1) + 1 >= options.count) stop.request();
  });
  const auto deadline = Clock::now() + std::chrono::duration<double>(options.timeout_s);
  while (!stop.requested()) {
    if (options.timeout_s > 0 && Clock::now() >= deadline) break;
    stop.waitFor(std::chrono::milliseconds(50));
  }
  std::lock_guard<std::mutex> lock(out_mutex);  // no line is cut off by the exit
  const auto stats = reader.stats();
  if (stats.dropped > 0)
    std::fprintf(stderr, "daisy echo: %llu invalid samples dropped\n", static_cast<unsigned long long>(stats.dropped));
  return options.count > 0 && printed.load() < options.count ? 1 : 0;
}

}  // namespace

int runTopics(const InspectOptions& options, runtime::StopSignal& stop) {
  transport::Participant participant(participantOptions(options, "daisy-topics"));
  std::mutex cameras_mutex;
  std::set<std::string> camera_names;
  std::vector<CountedTopic> topics;
  topics.push_back(countTopic<msg::CameraInfo>(participant, transport::topics::kCameraInfo, "CameraInfo",
                                               [&](const msg::CameraInfo& info) {
                                                 std::lock_guard<std::mutex> lock(cameras_mutex);
                                                 camera_names.insert(info.camera_name);
                                               }));
  topics.push_back(countTopic<msg::FrameFeatures>(participant, transport::topics::kFeatures, "FrameFeatures"));
  topics.push_back(countTopic<msg::HomographyEstimate>(participant, transport::topics::kHomography, "HomographyEstimate"));
  topics.push_back(countTopic<msg::VehiclePose>(participant, transport::topics::kVehiclePose, "VehiclePose"));
  topics.push_back(countTopic<msg::Odometry>(participant, transport::topics::kVehicleOdometry, "Odometry"));
  topics.push_back(countTopic<msg::TargetEstimate>(participant, transport::topics::kMapTargets, "TargetEstimate"));
  topics.push_back(countTopic<msg::UavHomography>(participant, transport::topics::kUavHomography, "UavHomography"));
  topics.push_back(countTopic<msg::UavError>(participant, transport::topics::kUavError, "UavError"));
  topics.push_back(countTopic<msg::VelocityCommand>(participant, transport::topics::kUavCommand, "VelocityCommand"));
  topics.push_back(countTopic<msg::SimTruth>(participant, transport::topics::kSimTruth, "SimTruth"));
  topics.push_back(countTopic<msg::Heartbeat>(participant, transport::topics::kHeartbeat, "Heartbeat"));
  std::set<std::string> subscribed_cameras;
  const auto end = Clock::now() + std::chrono::duration<double>(options.seconds);
  while (!stop.requested() && Clock::now() < end) {
    std::set<std::string> names;
    {
      std::lock_guard<std::mutex> lock(cameras_mutex);
      names = camera_names;
    }
    for (const std::string& name : names) {
      if (!subscribed_cameras.insert(name).second || name.empty()) continue;
      topics.push_back(countTopic<msg::Image>(participant, transport::topics::image(name), "Image"));
    }
    stop.waitFor(std::chrono::milliseconds(50));
  }
  const auto now = Clock::now();
  std::printf("%-36s %-20s %8s %9s %10s\n", "topic", "type", "writers", "samples", "samples/s");
  for (const CountedTopic& t : topics) {
    const double seconds = std::chrono::duration<double>(now - t.since).count();
    const std::uint64_t n = t.samples->load();
    std::printf("%-36s %-20s %8d %9llu %10.1f\n", t.topic.c_str(), t.type.c_str(), t.matched_writers(),
                static_cast<unsigned long long>(n), seconds > 0 ? static_cast<double>(n) / seconds : 0.0);
  }
  std::fflush(stdout);
  return 0;
}

int runHealth(const InspectOptions& options, runtime::StopSignal& stop) {
  transport::Participant participant(participantOptions(options, "daisy-health"));
  std::mutex mutex;
  std::map<std::uint64_t, msg::Heartbeat> first;  // by instance: a restart starts the comparison again
  std::optional<HealthVerdict> verdict;
  bool heard = false;
  const auto window_ns = static_cast<std::int64_t>(options.window_s * 1e9);
  auto reader = participant.createReader<msg::Heartbeat>(
      transport::topics::kHeartbeat, [&](transport::Sample<msg::Heartbeat>&& s) {
        if (!s.info.valid_data || s.data.service_name != options.service) return;
        std::lock_guard<std::mutex> lock(mutex);
        heard = true;
        if (verdict) return;
        const auto [it, fresh] = first.emplace(s.data.instance_id, s.data);
        if (fresh || s.data.stamp_ns - it->second.stamp_ns < window_ns) return;
        verdict = judgeHealth(it->second, s.data);
        stop.request();
      });
  const auto deadline = Clock::now() + std::chrono::duration<double>(options.timeout_s);
  while (!stop.requested() && Clock::now() < deadline) stop.waitFor(std::chrono::milliseconds(50));
  std::lock_guard<std::mutex> lock(mutex);
  if (!verdict) {
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%.1f s", options.timeout_s);
    std::fprintf(stderr, "%s: %s\n", options.service.c_str(),
                 heard ? (std::string("no second heartbeat within ") + seconds).c_str()
                       : (std::string("no heartbeat within ") + seconds).c_str());
    return 1;
  }
  std::fprintf(verdict->healthy ? stdout : stderr, "%s\n", verdict->reason.c_str());
  return verdict->healthy ? 0 : 1;
}

int runMap(const MapOptions& map, const InspectOptions& options, runtime::StopSignal& stop) {
  NamedFusedMap fused;
  if (!map.file.empty()) {
    MapFileView view = fusedMapFromFile(map.file);
    if (!view.ok) {
      std::fprintf(stderr, "daisy map: %s\n", view.error.c_str());
      return 1;
    }
    fused = std::move(view.fused);
  } else {
    transport::Participant participant(participantOptions(options, "daisy-map"));
    std::mutex mutex;
    auto reader = participant.createReader<msg::TargetEstimate>(
        transport::topics::kMapTargets, [&](transport::Sample<msg::TargetEstimate>&& s) {
          if (!s.info.valid_data) return;
          std::lock_guard<std::mutex> lock(mutex);
          fused.names[s.data.target_id] = s.data.target_name;
          if (fused.map.insert(s.data.target_id, runtime::toExternalEstimate(s.data)) == mapping::RecordResult::kInvalid)
            ++fused.refused;
        });
    const auto end = Clock::now() + std::chrono::duration<double>(map.seconds);
    while (!stop.requested() && Clock::now() < end) stop.waitFor(std::chrono::milliseconds(50));
    const auto stats = reader.stats();
    if (stats.dropped > 0)
      std::fprintf(stderr, "daisy map: %llu invalid samples dropped\n", static_cast<unsigned long long>(stats.dropped));
  }  // the reader is gone: no callback touches `fused` any more
  std::fputs((map.digest_only ? formatDigest(fused.map) : formatFusedMap(fused)).c_str(), stdout);
  return 0;
}

int runEcho(const InspectOptions& options, runtime::StopSignal& stop) {
  const std::string type = messageTypeOfTopic(options.topic);
  if (type == "Image") return echoTopic<msg::Image>(options, stop);
  if (type == "CameraInfo") return echoTopic<msg::CameraInfo>(options, stop);
  if (type == "FrameFeatures") return echoTopic<msg::FrameFeatures>(options, stop);
  if (type == "HomographyEstimate") return echoTopic<msg::HomographyEstimate>(options, stop);
  if (type == "VehiclePose") return echoTopic<msg::VehiclePose>(options, stop);
  if (type == "Odometry") return echoTopic<msg::Odometry>(options, stop);
  if (type == "TargetEstimate") return echoTopic<msg::TargetEstimate>(options, stop);
  if (type == "UavHomography") return echoTopic<msg::UavHomography>(options, stop);
  if (type == "UavError") return echoTopic<msg::UavError>(options, stop);
  if (type == "VelocityCommand") return echoTopic<msg::VelocityCommand>(options, stop);
  if (type == "SimTruth") return echoTopic<msg::SimTruth>(options, stop);
  if (type == "Heartbeat") return echoTopic<msg::Heartbeat>(options, stop);
  std::fprintf(stderr, "daisy: echo: unknown topic %s\n", options.topic.c_str());
  return 2;
}

}  // namespace daisy::tools
