// pipeline_probe: a passive observer of a running daisy pipeline for the integration tests and the
// pipeline benchmark. Subscribes to poses, heartbeats, features, homographies, map targets and the
// simulator's truth (topic `truth`, not in the default set) on one
// domain and prints one JSON object per received sample on stdout (flushed per line), each with
// recv_ns, the CLOCK_REALTIME receive time (the clock stamps are in), so a driver can measure
// latency (recv_ns - stamp_ns) and gaps. First line: {"e":"ready"} once every reader exists.
//
//   pipeline_probe --dds fastdds --domain 181 [--topics pose,heartbeat,features,homography,map,truth]
//                  [--duration-s S] [--interface ADDRESS]
// On loopback, unless --interface names the address to use (a network namespace's bridge: multicast
// discovery, no shared memory). Ends after --duration-s (0: until SIGINT/SIGTERM).

#include <signal.h>
#include <time.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <mutex>
#include <optional>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include "transport/participant.hpp"

namespace {

using daisy::transport::Participant;
using daisy::transport::ParticipantOptions;
using daisy::transport::Sample;
namespace msg = daisy::msg;
namespace topics = daisy::transport::topics;
using nlohmann::json;

std::int64_t realtimeNs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

std::mutex g_out_mutex;
void emit(const json& j) {
  const std::string line = j.dump();
  std::lock_guard<std::mutex> lock(g_out_mutex);
  std::fwrite(line.data(), 1, line.size(), stdout);
  std::fputc('\n', stdout);
  std::fflush(stdout);
}

int usage(const std::string& problem) {
  std::fprintf(stderr, "pipeline_probe: %s\nusage: pipeline_probe --dds fastdds|cyclonedds --domain N "
                       "[--topics pose,heartbeat,features,homography,map] [--duration-s S]\n",
               problem.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string dds = "fastdds";
  long domain = -1;
  double duration_s = 0.0;
  std::string interface;
  std::set<std::string> wanted = {"pose", "heartbeat", "features", "homography", "map"};
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (i + 1 >= argc) return usage("missing value after " + arg);
    const std::string value = argv[++i];
    if (arg == "--dds") {
      dds = value;
    } else if (arg == "--domain") {
      domain = std::strtol(value.c_str(), nullptr, 10);
    } else if (arg == "--interface") {
      interface = value;
    } else if (arg == "--duration-s") {
      duration_s = std::strtod(value.c_str(), nullptr);
    } else if (arg == "--topics") {
      wanted.clear();
      std::stringstream ss(value);
      for (std::string t; std::getline(ss, t, ',');) wanted.insert(t);
    } else {
      return usage("unknown option " + arg);
    }
  }
  const auto backend = daisy::transport::parseBackend(dds);
  if (!backend) return usage("--dds: unknown backend " + dds);
  if (domain < 0 || domain > 232) return usage("--domain: need 0..232");

  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  ParticipantOptions options = ParticipantOptions::loopback(*backend, static_cast<std::uint32_t>(domain));
  if (!interface.empty()) {
    options.interfaces = {interface};
    options.peers.clear();
    options.multicast = true;
    options.shared_memory = false;
  }
  Participant participant(options);
  auto has = [&](const char* t) { return wanted.count(t) > 0; };

  std::optional<daisy::transport::Reader<msg::VehiclePose>> poses;
  std::optional<daisy::transport::Reader<msg::Heartbeat>> heartbeats;
  std::optional<daisy::transport::Reader<msg::FrameFeatures>> features;
  std::optional<daisy::transport::Reader<msg::HomographyEstimate>> homographies;
  std::optional<daisy::transport::Reader<msg::TargetEstimate>> targets;
  std::optional<daisy::transport::Reader<msg::SimTruth>> truth;
  if (has("pose")) {
    // Keep every pose (the default keep-last 1 per instance could merge two before the callback).
    auto qos = daisy::transport::defaultQos<msg::VehiclePose>();
    qos.depth = 64;
    poses.emplace(participant.createReader<msg::VehiclePose>(
        topics::kVehiclePose,
        [](Sample<msg::VehiclePose>&& s) {
          const auto recv = realtimeNs();
          if (!s.info.valid_data) return;
          const auto& p = s.data;
          json sources = json::array();
          for (const auto& src : p.sources) sources.push_back({src.target_id, src.camera_id, src.paper_case});
          emit({{"e", "pose"}, {"recv_ns", recv}, {"stamp_ns", p.stamp_ns}, {"vehicle_id", p.vehicle_id},
                {"source_id", p.source_id}, {"position", p.T_G_V.position_m},
                {"quaternion_wxyz", p.T_G_V.quaternion_wxyz}, {"sources", sources},
                {"coasted", p.status == msg::PoseStatus::kCoasted}});
        },
        qos));
  }
  if (has("heartbeat")) {
    auto qos = daisy::transport::defaultQos<msg::Heartbeat>();
    qos.depth = 16;
    heartbeats.emplace(participant.createReader<msg::Heartbeat>(
        topics::kHeartbeat,
        [](Sample<msg::Heartbeat>&& s) {
          const auto recv = realtimeNs();
          if (!s.info.valid_data) return;
          const auto& h = s.data;
          json counters = json::object();
          for (const auto& c : h.counters) counters[c.name] = c.value;
          emit({{"e", "heartbeat"}, {"recv_ns", recv}, {"stamp_ns", h.stamp_ns}, {"service_id", h.service_id},
                {"instance_id", h.instance_id}, {"service_name", h.service_name}, {"pid", h.pid},
                {"state", static_cast<int>(h.state)}, {"detail", h.detail}, {"counters", counters}});
        },
        qos));
  }
  if (has("features")) {
    auto qos = daisy::transport::defaultQos<msg::FrameFeatures>();
    qos.depth = 64;
    features.emplace(participant.createReader<msg::FrameFeatures>(
        topics::kFeatures,
        [](Sample<msg::FrameFeatures>&& s) {
          const auto recv = realtimeNs();
          if (!s.info.valid_data) return;
          const auto& f = s.data;
          json ids = json::array();
          for (const auto& t : f.targets) ids.push_back(t.target_id);
          emit({{"e", "features"}, {"recv_ns", recv}, {"stamp_ns", f.stamp_ns}, {"camera_id", f.camera_id},
                {"vehicle_id", f.vehicle_id}, {"seq", f.sequence_number}, {"targets", ids}});
        },
        qos));
  }
  if (has("homography")) {
    auto qos = daisy::transport::defaultQos<msg::HomographyEstimate>();
    qos.depth = 64;
    homographies.emplace(participant.createReader<msg::HomographyEstimate>(
        topics::kHomography,
        [](Sample<msg::HomographyEstimate>&& s) {
          const auto recv = realtimeNs();
          if (!s.info.valid_data) return;
          const auto& h = s.data;
          emit({{"e", "homography"}, {"recv_ns", recv}, {"stamp_ns", h.stamp_ns}, {"camera_id", h.camera_id},
                {"target_id", h.target_id}, {"vehicle_id", h.vehicle_id}, {"seq", h.sequence_number},
                {"chosen", h.chosen_index}, {"candidates", h.candidates.size()}});
        },
        qos));
  }
  if (has("truth")) {
    auto qos = daisy::transport::defaultQos<msg::SimTruth>();
    qos.depth = 64;
    truth.emplace(participant.createReader<msg::SimTruth>(
        topics::kSimTruth,
        [](Sample<msg::SimTruth>&& s) {
          const auto recv = realtimeNs();
          if (!s.info.valid_data || s.data.kind != msg::EntityKind::kVehicle) return;
          const auto& t = s.data;
          emit({{"e", "truth"}, {"recv_ns", recv}, {"stamp_ns", t.stamp_ns}, {"name", t.name},
                {"position", t.T_G_E.position_m}, {"quaternion_wxyz", t.T_G_E.quaternion_wxyz}});
        },
        qos));
  }
  if (has("map")) {
    targets.emplace(participant.createReader<msg::TargetEstimate>(
        topics::kMapTargets,
        [](Sample<msg::TargetEstimate>&& s) {
          const auto recv = realtimeNs();
          if (!s.info.valid_data) return;
          const auto& t = s.data;
          emit({{"e", "map"}, {"recv_ns", recv}, {"stamp_ns", t.stamp_ns}, {"target_id", t.target_id},
                {"source_id", t.source_id}, {"target_name", t.target_name}, {"code", t.code},
                {"status", static_cast<int>(t.status)}, {"observations", t.observation_count},
                {"revision", t.revision}, {"position", t.T_G_T.position_m},
                {"quaternion_wxyz", t.T_G_T.quaternion_wxyz}});
        },
        daisy::transport::defaultQos<msg::TargetEstimate>()));
  }
  emit({{"e", "ready"}, {"recv_ns", realtimeNs()}});

  if (duration_s > 0) {
    timespec timeout{};
    timeout.tv_sec = static_cast<time_t>(duration_s);
    timeout.tv_nsec = static_cast<long>((duration_s - static_cast<double>(timeout.tv_sec)) * 1e9);
    sigtimedwait(&signals, nullptr, &timeout);
  } else {
    int sig = 0;
    sigwait(&signals, &sig);
  }
  json stats = json::object();
  auto add = [&](const char* name, const auto& reader) {
    if (!reader) return;
    const auto st = reader->stats();
    stats[name] = {{"received", st.received}, {"delivered", st.delivered}, {"dropped", st.dropped}};
  };
  add("pose", poses);
  add("heartbeat", heartbeats);
  add("features", features);
  add("homography", homographies);
  add("map", targets);
  add("truth", truth);
  emit({{"e", "end"}, {"recv_ns", realtimeNs()}, {"stats", stats}});
  return 0;
}
