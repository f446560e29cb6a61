#include "bench_link.hpp"

#include <cstdlib>

namespace daisy::transport::bench {

const char* pingTopic(Channel channel) {
  return channel == Channel::kLatency ? "daisy/bench/ping" : "daisy/bench/burst_ping";
}

const char* pongTopic(Channel channel) {
  return channel == Channel::kLatency ? "daisy/bench/pong" : "daisy/bench/burst_pong";
}

Qos benchQos(Channel channel) {
  Qos qos = qosProfile(QosProfile::kState);
  if (channel == Channel::kLatency) {
    qos.depth = 1;
    if (const char* d = std::getenv("DAISY_BENCH_DEPTH")) qos.depth = std::atoi(d);
  } else {
    qos.depth = 64;  // >= the throughput window
  }
  qos.max_blocking_ms = 5000;
  return qos;
}

}  // namespace daisy::transport::bench
