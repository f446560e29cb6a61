#include "bench_link.hpp"

#include <cstdlib>

namespace daisy::transport::bench {

std::string pingTopic(const LinkConfig& config, Channel channel) {
  return "daisy/bench/" + config.path + (channel == Channel::kLatency ? "/ping" : "/burst_ping");
}

std::string pongTopic(const LinkConfig& config, Channel channel) {
  return "daisy/bench/" + config.path + (channel == Channel::kLatency ? "/pong" : "/burst_pong");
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
