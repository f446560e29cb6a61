// pipeline_fault_publisher: sends bad input to a running daisy pipeline, one kind at a time, so a
// test can check that the receiving service drops it, counts it by reason in its heartbeat and keeps
// running. Written on common/transport like any service; daisy's Writer does not validate, so
// NaNs and malformed images go out as given.
//
//   pipeline_fault_publisher --dds fastdds --domain 190 --kind KIND [--count N] [--interval-ms M]
//       [--camera NAME] [--vehicle NAME] [--code C] [--width W --height H] [--readers R]
// It waits (at most 10 s) until R readers matched its writer before sending. [--stale-ms MS]
//
// Kinds aimed at a feature service (topic daisy/camera/<camera>/image):
//   image_wrong_step       step < width * bytes per pixel (pixels = height * step)
//   image_wrong_size       a consistent mono8 image of another size than the camera's (--width/--height
//                          give the camera's; the image is half of it)
//   image_unknown_encoding encoding "yuv422"
//   image_truncated        pixels shorter than height * step
// Kinds aimed at a fusion service (topics daisy/homography and daisy/features):
//   homography_unknown_target, homography_unknown_camera, homography_nan, homography_stale,
//   features_unknown_target, features_unknown_camera, features_nan, features_stale
// "unknown target": an AprilTag code (--code, default 577) that is in no scenario; "unknown camera": a
// camera name no scenario has; "stale": stamped --stale-ms (default 500) before now, an instant the fusion
// has already estimated (much older stamps are taken for a restarted simulator's stream by the homography
// (>= 1 s) and fusion (>= 5 s) services, by design); "nan": one NaN in G (homography) or in
// a corner (features). Prints one JSON line when done: {"kind", "topic", "sent", "matched"}.

#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <string>
#include <thread>

#include "runtime/ids.hpp"
#include "transport/participant.hpp"

namespace {

namespace msg = daisy::msg;
namespace topics = daisy::transport::topics;
using daisy::runtime::stableId;
using daisy::runtime::targetKey;

std::int64_t realtimeNs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

struct Options {
  std::string dds = "fastdds";
  long domain = -1;
  std::string kind;
  int count = 20;
  int interval_ms = 20;
  std::string camera = "wmr1-fwd";
  std::string vehicle = "wmr1";
  std::uint32_t code = 577;
  std::uint32_t width = 640;
  std::uint32_t height = 480;
  int readers = 1;
  int stale_ms = 500;
};

int usage(const std::string& problem) {
  std::fprintf(stderr,
               "pipeline_fault_publisher: %s\nusage: pipeline_fault_publisher --dds fastdds|cyclonedds --domain N "
               "--kind KIND [--count N] [--interval-ms M] [--camera NAME] [--vehicle NAME] [--code C] "
               "[--width W] [--height H] [--readers R] [--stale-ms MS]\n",
               problem.c_str());
  return 2;
}

msg::Image goodImage(const Options& o, std::uint64_t seq) {
  msg::Image image;
  image.camera_id = stableId(o.camera);
  image.vehicle_id = stableId(o.vehicle);
  image.stamp_ns = realtimeNs();
  image.sequence_number = 1'000'000 + seq;
  image.width_px = o.width;
  image.height_px = o.height;
  image.step_bytes = o.width;
  image.encoding = "mono8";
  image.pixels.assign(std::size_t{o.width} * o.height, 128);
  return image;
}

/// Corners of a plausible 100 px square in the middle of the image, with 0.01 px^2 covariances.
msg::TargetObservation plausibleObservation(std::uint32_t code, const Options& o) {
  msg::TargetObservation t;
  t.family = std::string(daisy::runtime::kAprilTagFamily);
  t.code = code;
  t.target_id = targetKey(daisy::runtime::kAprilTagFamily, code);
  const double cx = o.width / 2.0, cy = o.height / 2.0;
  t.corners_px = {cx - 50, cy + 50, cx + 50, cy + 50, cx + 50, cy - 50, cx - 50, cy - 50};
  for (int i = 0; i < 4; ++i) {
    t.corner_covariance_px2[4 * i + 0] = 0.01;
    t.corner_covariance_px2[4 * i + 3] = 0.01;
  }
  return t;
}

msg::HomographyEstimate plausibleHomography(const Options& o, std::uint64_t seq) {
  msg::HomographyEstimate h;
  h.camera_id = stableId(o.camera);
  h.vehicle_id = stableId(o.vehicle);
  h.reference_camera_id = h.camera_id;
  h.target_id = targetKey(daisy::runtime::kAprilTagFamily, 0);
  h.stamp_ns = realtimeNs();
  h.sequence_number = 1'000'000 + seq;
  h.G = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  h.H = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  h.G_plane = {600, 0, 320, 0, 600, 240, 0, 0, 1};
  h.alpha = 1.0;
  h.reference_distance_m = 2.0;
  msg::DecompositionCandidate c;
  c.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  c.x_h = {0, 0, 0};
  c.n = {0, 0, 1};
  c.visible = true;
  h.candidates = {c};
  h.chosen_index = 0;
  h.margin = 1.0;
  h.choice_reason = "fault injection";
  return h;
}

template <class T>
int publish(daisy::transport::Participant& participant, const std::string& topic, const Options& o,
            const std::string& kind, const std::function<T(std::uint64_t)>& make,
            const daisy::transport::Qos& qos = daisy::transport::defaultQos<T>()) {
  auto writer = participant.createWriter<T>(topic, qos);
  // Wait for the service's reader: a fault sent before matching would be lost, not dropped.
  const bool matched = writer.waitForReaders(o.readers, std::chrono::seconds(10));
  // Matching is per pair of participants: give the other readers of the topic a moment too.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  int sent = 0;
  for (int i = 0; i < o.count; ++i) {
    if (writer.write(make(static_cast<std::uint64_t>(i)))) ++sent;
    std::this_thread::sleep_for(std::chrono::milliseconds(o.interval_ms));
  }
  // Reliable samples need time to be acknowledged before the participant goes away.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  std::printf("{\"kind\": \"%s\", \"topic\": \"%s\", \"sent\": %d, \"matched\": %s}\n", kind.c_str(), topic.c_str(),
              sent, matched ? "true" : "false");
  std::fflush(stdout);
  return matched && sent == o.count ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (i + 1 >= argc) return usage("missing value after " + arg);
    const std::string value = argv[++i];
    if (arg == "--dds") o.dds = value;
    else if (arg == "--domain") o.domain = std::strtol(value.c_str(), nullptr, 10);
    else if (arg == "--kind") o.kind = value;
    else if (arg == "--count") o.count = std::atoi(value.c_str());
    else if (arg == "--interval-ms") o.interval_ms = std::atoi(value.c_str());
    else if (arg == "--camera") o.camera = value;
    else if (arg == "--vehicle") o.vehicle = value;
    else if (arg == "--code") o.code = static_cast<std::uint32_t>(std::strtoul(value.c_str(), nullptr, 10));
    else if (arg == "--width") o.width = static_cast<std::uint32_t>(std::strtoul(value.c_str(), nullptr, 10));
    else if (arg == "--readers") o.readers = std::atoi(value.c_str());
    else if (arg == "--stale-ms") o.stale_ms = std::atoi(value.c_str());
    else if (arg == "--height") o.height = static_cast<std::uint32_t>(std::strtoul(value.c_str(), nullptr, 10));
    else return usage("unknown option " + arg);
  }
  const auto backend = daisy::transport::parseBackend(o.dds);
  if (!backend) return usage("--dds: unknown backend " + o.dds);
  if (o.domain < 0 || o.domain > 232) return usage("--domain: need 0..232");
  if (o.count <= 0 || o.interval_ms < 0) return usage("--count must be > 0, --interval-ms >= 0");
  if (o.width < 4 || o.height < 4) return usage("--width/--height must be >= 4");

  daisy::transport::Participant participant(
      daisy::transport::ParticipantOptions::loopback(*backend, static_cast<std::uint32_t>(o.domain)));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::string image_topic = topics::image(o.camera);
  const std::int64_t stale_ns = std::int64_t{o.stale_ms} * 1'000'000;

  using Image = msg::Image;
  using Hom = msg::HomographyEstimate;
  using Feat = msg::FrameFeatures;
  const std::string& k = o.kind;
  if (k == "image_wrong_step") {
    return publish<Image>(participant, image_topic, o, k, [&](std::uint64_t i) {
      Image m = goodImage(o, i);
      m.step_bytes = o.width - 1;
      m.pixels.resize(std::size_t{m.step_bytes} * m.height_px);
      return m;
    });
  }
  if (k == "image_wrong_size") {
    return publish<Image>(participant, image_topic, o, k, [&](std::uint64_t i) {
      Options half = o;
      half.width = o.width / 2;
      half.height = o.height / 2;
      return goodImage(half, i);
    });
  }
  if (k == "image_unknown_encoding") {
    return publish<Image>(participant, image_topic, o, k, [&](std::uint64_t i) {
      Image m = goodImage(o, i);
      m.encoding = "yuv422";
      return m;
    });
  }
  if (k == "image_truncated") {
    return publish<Image>(participant, image_topic, o, k, [&](std::uint64_t i) {
      Image m = goodImage(o, i);
      m.pixels.resize(m.pixels.size() / 2);
      return m;
    });
  }
  if (k == "homography_unknown_target") {
    return publish<Hom>(participant, topics::kHomography, o, k, [&](std::uint64_t i) {
      Hom h = plausibleHomography(o, i);
      h.target_id = targetKey(daisy::runtime::kAprilTagFamily, o.code);
      return h;
    });
  }
  if (k == "homography_unknown_camera") {
    return publish<Hom>(participant, topics::kHomography, o, k, [&](std::uint64_t i) {
      Hom h = plausibleHomography(o, i);
      h.camera_id = stableId("no-such-camera");
      h.reference_camera_id = h.camera_id;
      return h;
    });
  }
  if (k == "homography_nan") {
    return publish<Hom>(participant, topics::kHomography, o, k, [&](std::uint64_t i) {
      Hom h = plausibleHomography(o, i);
      h.G[4] = nan;
      return h;
    });
  }
  if (k == "homography_stale") {
    return publish<Hom>(participant, topics::kHomography, o, k, [&](std::uint64_t i) {
      Hom h = plausibleHomography(o, i);
      h.stamp_ns -= stale_ns;
      return h;
    });
  }
  auto features = [&](std::uint64_t i, std::uint32_t code) {
    Feat f;
    f.camera_id = stableId(o.camera);
    f.vehicle_id = stableId(o.vehicle);
    f.stamp_ns = realtimeNs();
    f.sequence_number = 1'000'000 + i;
    f.targets = {plausibleObservation(code, o)};
    return f;
  };
  if (k == "features_unknown_target") {
    return publish<Feat>(participant, topics::kFeatures, o, k, [&](std::uint64_t i) { return features(i, o.code); });
  }
  if (k == "features_unknown_camera") {
    return publish<Feat>(participant, topics::kFeatures, o, k, [&](std::uint64_t i) {
      Feat f = features(i, 0);
      f.camera_id = stableId("no-such-camera");
      return f;
    });
  }
  if (k == "features_nan") {
    return publish<Feat>(participant, topics::kFeatures, o, k, [&](std::uint64_t i) {
      Feat f = features(i, 0);
      f.targets[0].corners_px[3] = nan;
      return f;
    });
  }
  if (k == "features_stale") {
    return publish<Feat>(participant, topics::kFeatures, o, k, [&](std::uint64_t i) {
      Feat f = features(i, 0);
      f.stamp_ns -= stale_ns;
      return f;
    });
  }
  return usage("--kind: unknown kind '" + k + "'");
}
