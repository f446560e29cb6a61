// transport_raw_image_reader --domain N --width W --height H --frames F [--timeout-s S]
//
// Reads the large-image stream with Cyclone's C API and the idlc type (dds_take into daisy_Image),
// not daisy's reader: proves that what daisy's Cyclone Image type writes is Cyclone's own wire
// form. Prints "RESULT images received K of F, corrupt C" as transport_peer's image reader does.
// The "ready" heartbeat that starts the writer goes out through daisy's API, which shares the
// process's Cyclone domain.

#include <dds/dds.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "daisy.h"
#include "image_frames.hpp"
#include "transport/cyclonedds/cyclonedds_convert.hpp"
#include "transport/cyclonedds/cyclonedds_qos.hpp"
#include "transport/participant.hpp"

using namespace daisy::transport;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  std::uint32_t domain = 38, width = 0, height = 0;
  std::uint64_t frames = 0;
  int timeout_s = 30;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--domain") domain = static_cast<std::uint32_t>(std::stoul(v));
    else if (a == "--width") width = static_cast<std::uint32_t>(std::stoul(v));
    else if (a == "--height") height = static_cast<std::uint32_t>(std::stoul(v));
    else if (a == "--frames") frames = std::stoull(v);
    else if (a == "--timeout-s") timeout_s = std::stoi(v);
  }
  if (width == 0 || height == 0 || frames == 0) {
    std::fprintf(stderr, "usage: transport_raw_image_reader --domain N --width W --height H --frames F\n");
    return 64;
  }
  alarm(static_cast<unsigned>(timeout_s + 10));
  Participant daisy_side(ParticipantOptions::loopback(Backend::kCycloneDds, domain));
  auto ready = daisy_side.createWriter<daisy::msg::Heartbeat>("daisy/test/ready", qosProfile(QosProfile::kMap));

  const dds_entity_t participant = dds_create_participant(domain, nullptr, nullptr);
  const dds_entity_t topic = dds_create_topic(participant, &daisy_Image_desc, testing::kImageTopic, nullptr, nullptr);
  dds_qos_t* qos = dds_create_qos();
  cyclonedds::applyQos(defaultQos<daisy::msg::Image>(), qos, false);
  const dds_entity_t reader = dds_create_reader(participant, topic, qos, nullptr);
  dds_delete_qos(qos);
  if (participant < 0 || topic < 0 || reader < 0) {
    std::fprintf(stderr, "transport_raw_image_reader: Cyclone set-up failed\n");
    return 10;
  }
  const auto deadline = Clock::now() + std::chrono::seconds(timeout_s);
  for (dds_subscription_matched_status_t m{}; m.current_count == 0 && Clock::now() < deadline;) {
    dds_get_subscription_matched_status(reader, &m);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ready.write(testing::makeSample<daisy::msg::Heartbeat>(99, 1));

  testing::FrameTally tally;
  while (tally.intact.size() < frames && Clock::now() < deadline) {
    void* samples[4] = {nullptr};
    dds_sample_info_t infos[4];
    const dds_return_t n = dds_take(reader, samples, infos, 4, 4);
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      daisy::msg::Image image;
      cyclonedds::fromCyclone(*static_cast<const daisy_Image*>(samples[i]), image);
      tally.record(image, width, height);
    }
    if (n > 0) dds_return_loan(reader, samples, n);
    else std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  dds_delete(participant);
  std::printf("RESULT images received %zu of %llu, corrupt %llu\n", tally.intact.size(),
              static_cast<unsigned long long>(frames), static_cast<unsigned long long>(tally.corrupt));
  std::fflush(stdout);
  return tally.intact.size() == frames && tally.corrupt == 0 ? 0 : 1;
}
