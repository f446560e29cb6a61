#pragma once
/// daisy's options and QoS as Fast DDS 2.9 QoS objects: the backend and the benchmark's raw
/// vendor path use the same ones, so a comparison measures the API and not the configuration.

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "transport/options.hpp"
#include "transport/qos.hpp"

namespace daisy::transport::fastdds {

/// Transports (UDPv4 with interface whitelist and socket buffers, shared memory with the
/// large-sample segment), unicast peers, multicast off, discovery-server client.
eprosima::fastdds::dds::DomainParticipantQos participantQos(const ParticipantOptions& options);
eprosima::fastdds::dds::DataWriterQos writerQos(const Qos& qos);
eprosima::fastdds::dds::DataReaderQos readerQos(const Qos& qos);

}  // namespace daisy::transport::fastdds
