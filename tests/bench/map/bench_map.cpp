// bench_map: the fleet's fused target map at scale (mapping/fused_map.hpp).
//
//   bench_map merge [--targets 10000 --sources 50 --per-target 5]
//     In one process: builds the fused map of every record, then times single inserts of newer records
//     into the full map (p50/p99/max), the same into one target held by every source (the worst case of
//     a merge), the digest, and the heap the map takes per target. One JSON object on stdout.
//   bench_map serve --dds D --domain N [...]   publishes every record on daisy/map/targets (one writer per
//     source), prints "ready <records> <digest>" and waits until its standard input closes.
//   bench_map join --dds D --domain N --expect R [--timeout-s 30]
//     a late joiner: from the creation of its participant until it holds R records; one JSON object.
//
// The records: target k (1..targets) is estimated by `per-target` of the sources, spread evenly; one
// target in ten has one record 10 cm off its others (a conflict the gate must find).

#include <malloc.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "mapping/fused_map.hpp"
#include "runtime/ids.hpp"
#include "runtime/localization_messages.hpp"
#include "transport/participant.hpp"

namespace {

using namespace daisy;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string mode;
  int targets = 10000, sources = 50, per_target = 5;
  std::string dds = "fastdds";
  std::uint32_t domain = 0;
  std::size_t expect = 0;
  double timeout_s = 30;
};

struct Record {
  std::uint64_t target_id;
  int source;  ///< index of the source (sourceId(source) is the estimate's source_id)
  mapping::ExternalEstimate estimate;
};

std::uint64_t sourceId(int k) { return runtime::stableId("bench/source/" + std::to_string(k)); }
std::uint64_t targetId(int k) { return runtime::targetKey(runtime::kAprilTagFamily, static_cast<std::uint32_t>(k)); }

/// Source `source`'s estimate of `target`; the first of a target's sources (recordsOf) is 10 cm off on one
/// target in ten.
mapping::ExternalEstimate estimateOf(int target, int source, int sources, std::uint64_t revision, std::mt19937& rng) {
  std::normal_distribution<double> noise(0, 0.002);
  mapping::ExternalEstimate e;
  e.source_id = sourceId(source);
  e.status = mapping::TargetStatus::kCalibrated;
  e.T_G_T = mapping::Pose::Identity();
  e.T_G_T.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  e.T_G_T.translation() = Eigen::Vector3d(1.15 * (target % 100) + noise(rng), 3.0 * (target / 100) + noise(rng), 2.5);
  const bool odd_one = target % 10 == 0 && source == (target * 7) % sources;
  if (odd_one) e.T_G_T.translation().x() += 0.1;
  mapping::Vector6 d;
  d << 4e-6, 4e-6, 4e-6, 1e-6, 1e-6, 1e-6;
  e.covariance = d.asDiagonal();
  e.covariance(0, 1) = e.covariance(1, 0) = 1e-6;
  e.observation_count = 6;
  e.revision = revision;
  e.stamp_ns = static_cast<std::int64_t>(revision) * 1000;
  return e;
}

std::vector<Record> recordsOf(const Options& o) {
  std::mt19937 rng(1);
  std::vector<Record> out;
  for (int t = 1; t <= o.targets; ++t)
    for (int j = 0; j < o.per_target; ++j) {
      const int source = (t * 7 + j * (o.sources / o.per_target)) % o.sources;
      out.push_back({targetId(t), source, estimateOf(t, source, o.sources, 1, rng)});
    }
  return out;
}

msg::TargetEstimate messageOf(const Record& r) {
  mapping::MapEntry entry;
  entry.info.target_id = r.target_id;
  entry.info.name = "t" + std::to_string(r.target_id & 0xffffffffULL);
  entry.info.family = runtime::kAprilTagFamily;
  entry.info.code = static_cast<std::uint32_t>(r.target_id & 0xffffffffULL);
  entry.info.width_m = 0.3;
  entry.status = r.estimate.status;
  entry.T_G_T = r.estimate.T_G_T;
  entry.covariance = r.estimate.covariance;
  entry.observation_count = r.estimate.observation_count;
  entry.revision = r.estimate.revision;
  entry.stamp_ns = r.estimate.stamp_ns;
  return runtime::toMessage(entry, r.estimate.source_id, r.estimate.stamp_ns);
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

int runMerge(const Options& o) {
  const std::vector<Record> records = recordsOf(o);
  const std::size_t heap_before = mallinfo2().uordblks;
  auto map = std::make_unique<mapping::FusedMap>();
  const auto t0 = Clock::now();
  for (const auto& r : records) map->insert(r.target_id, r.estimate);
  const double build_s = std::chrono::duration<double>(Clock::now() - t0).count();
  const std::size_t heap_after = mallinfo2().uordblks;

  // Newer records of random (target, source) pairs into the full map.
  std::mt19937 rng(2);
  std::uniform_int_distribution<std::size_t> pick(0, records.size() - 1);
  std::vector<double> insert_us;
  const int inserts = 100000;
  insert_us.reserve(inserts);
  for (int k = 0; k < inserts; ++k) {
    const Record& r = records[pick(rng)];
    const int target = static_cast<int>(r.target_id & 0xffffffffULL);
    const mapping::ExternalEstimate e = estimateOf(target, r.source, o.sources, 2 + static_cast<std::uint64_t>(k), rng);
    const auto a = Clock::now();
    map->insert(r.target_id, e);
    insert_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - a).count());
  }
  // The worst case: one target that every source estimates.
  mapping::FusedMap crowded;
  for (int s = 0; s < o.sources; ++s) crowded.insert(targetId(1), estimateOf(10, s, o.sources, 1, rng));
  std::vector<double> crowded_us;
  for (int k = 0; k < 20000; ++k) {
    const mapping::ExternalEstimate e = estimateOf(10, k % o.sources, o.sources, 2 + static_cast<std::uint64_t>(k), rng);
    const auto a = Clock::now();
    crowded.insert(targetId(1), e);
    crowded_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - a).count());
  }
  // The digest (kept up to date by every insert), and what walking every target would cost instead.
  std::vector<double> digest_us;
  std::uint64_t sink = 0;
  for (int k = 0; k < 1000; ++k) {
    const auto a = Clock::now();
    sink ^= map->digest();
    digest_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - a).count());
  }
  const auto w0 = Clock::now();
  for (const auto& [id, t] : map->targets()) sink ^= runtime::stableId(std::string_view(reinterpret_cast<const char*>(&t.digest), 8)) + id;
  const double walk_ms = std::chrono::duration<double, std::milli>(Clock::now() - w0).count();

  const double heap_per_target = static_cast<double>(heap_after - heap_before) / o.targets;
  std::printf(
      "{\"targets\": %d, \"sources\": %d, \"records\": %zu, \"conflicts\": %zu, \"build_s\": %.3f, "
      "\"insert_us\": {\"p50\": %.2f, \"p99\": %.2f, \"max\": %.2f, \"count\": %d}, "
      "\"insert_into_target_of_%d_sources_us\": {\"p50\": %.2f, \"p99\": %.2f, \"max\": %.2f}, "
      "\"digest_us\": {\"p50\": %.3f, \"p99\": %.3f}, \"digest_walk_ms\": %.3f, \"heap_bytes_per_target\": %.0f, "
      "\"heap_bytes_per_record\": %.0f, \"sink\": %llu}\n",
      o.targets, o.sources, map->recordCount(), map->conflictCount(), build_s, percentile(insert_us, 0.5),
      percentile(insert_us, 0.99), percentile(insert_us, 1.0), inserts, o.sources, percentile(crowded_us, 0.5),
      percentile(crowded_us, 0.99), percentile(crowded_us, 1.0), percentile(digest_us, 0.5), percentile(digest_us, 0.99),
      walk_ms, heap_per_target, heap_per_target / o.per_target, static_cast<unsigned long long>(sink & 1));
  return 0;
}

transport::Participant participantFor(const Options& o, const char* name) {
  auto options = transport::ParticipantOptions::loopback(*transport::parseBackend(o.dds), o.domain);
  options.name = name;
  return transport::Participant(options);
}

int runServe(const Options& o) {
  const std::vector<Record> records = recordsOf(o);
  transport::Participant participant = participantFor(o, "bench-map-serve");
  std::vector<transport::Writer<msg::TargetEstimate>> writers;
  for (int s = 0; s < o.sources; ++s)
    writers.push_back(participant.createWriter<msg::TargetEstimate>(transport::topics::kMapTargets));
  mapping::FusedMap map;  // of what was sent, for the joiner's digest to be compared with
  for (const auto& r : records) {
    const msg::TargetEstimate m = messageOf(r);
    map.insert(m.target_id, runtime::toExternalEstimate(m));
    if (!writers[static_cast<std::size_t>(r.source)].write(m)) {
      std::fprintf(stderr, "bench_map serve: write failed\n");
      return 1;
    }
  }
  std::printf("ready %zu %s\n", map.recordCount(), mapping::digestToHex(map.digest()).c_str());
  std::fflush(stdout);
  char c;
  while (::read(0, &c, 1) > 0) {
  }
  return 0;
}

int runJoin(const Options& o) {
  const auto t0 = Clock::now();
  std::mutex mutex;
  mapping::FusedMap map;
  std::atomic<bool> done{false};
  double all_s = 0, first_s = -1;
  transport::Participant participant = participantFor(o, "bench-map-join");
  auto reader = participant.createReader<msg::TargetEstimate>(
      transport::topics::kMapTargets, [&](transport::Sample<msg::TargetEstimate>&& s) {
        if (!s.info.valid_data) return;
        std::lock_guard<std::mutex> lock(mutex);
        if (first_s < 0) first_s = std::chrono::duration<double>(Clock::now() - t0).count();
        map.insert(s.data.target_id, runtime::toExternalEstimate(s.data));
        if (!done && map.recordCount() >= o.expect) {
          all_s = std::chrono::duration<double>(Clock::now() - t0).count();
          done = true;
        }
      });
  const auto deadline = t0 + std::chrono::duration<double>(o.timeout_s);
  while (!done && Clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::lock_guard<std::mutex> lock(mutex);
  std::printf("{\"dds\": \"%s\", \"records\": %zu, \"expected\": %zu, \"seconds_to_first\": %.3f, \"seconds_to_all\": %.3f, "
              "\"digest\": \"%s\"}\n",
              o.dds.c_str(), map.recordCount(), o.expect, first_s, done ? all_s : -1.0,
              mapping::digestToHex(map.digest()).c_str());
  return done ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_map merge|serve|join [--targets N --sources N --per-target N --dds D "
                         "--domain N --expect R --timeout-s S]\n");
    return 2;
  }
  o.mode = argv[1];
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string key = argv[i], value = argv[i + 1];
    if (key == "--targets") o.targets = std::stoi(value);
    else if (key == "--sources") o.sources = std::stoi(value);
    else if (key == "--per-target") o.per_target = std::stoi(value);
    else if (key == "--dds") o.dds = value;
    else if (key == "--domain") o.domain = static_cast<std::uint32_t>(std::stoul(value));
    else if (key == "--expect") o.expect = std::stoul(value);
    else if (key == "--timeout-s") o.timeout_s = std::stod(value);
    else {
      std::fprintf(stderr, "bench_map: unknown option %s\n", key.c_str());
      return 2;
    }
  }
  try {
    if (o.mode == "merge") return runMerge(o);
    if (o.mode == "serve") return runServe(o);
    if (o.mode == "join") return runJoin(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_map: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "bench_map: unknown mode %s\n", o.mode.c_str());
  return 2;
}
