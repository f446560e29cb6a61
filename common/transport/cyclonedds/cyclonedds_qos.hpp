#pragma once
/// daisy's options and QoS as Cyclone DDS 0.10 configuration and QoS: the backend and the
/// benchmark's raw vendor path use the same ones.

#include <dds/dds.h>

#include <string>

#include "transport/options.hpp"
#include "transport/qos.hpp"

namespace daisy::transport::cyclonedds {

/// The domain configuration (XML) for the options, large-sample profile included.
std::string configXml(const ParticipantOptions& options);
/// Sets reliability, durability (and durability service), history and, for writers, no
/// auto-dispose on unregister.
void applyQos(const Qos& qos, dds_qos_t* q, bool writer);

}  // namespace daisy::transport::cyclonedds
