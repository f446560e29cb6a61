/* deploy_outside_pose_reader DOMAIN COUNT TIMEOUT_S
 *
 * A DDS program that is not daisy: plain C, Cyclone DDS's C API, the types idlc made from idl/daisy.idl,
 * Cyclone's default configuration (multicast on the default interface). It reads daisy/vehicle/pose
 * until COUNT poses arrived or TIMEOUT_S passed, and prints one line per vehicle and
 * "RESULT poses N". Exit 0 when COUNT poses arrived. tests/deploy runs it in a container on a
 * deployment's compose network. */
#include <dds/dds.h>
#include <stdio.h>
#include <stdlib.h>

#include "daisy.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: deploy_outside_pose_reader DOMAIN COUNT TIMEOUT_S\n");
    return 64;
  }
  const dds_domainid_t domain = (dds_domainid_t)strtoul(argv[1], NULL, 10);
  const long wanted = strtol(argv[2], NULL, 10);
  const dds_time_t deadline = dds_time() + DDS_SECS(strtol(argv[3], NULL, 10));
  const dds_entity_t participant = dds_create_participant(domain, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "dds_create_participant: %s\n", dds_strretcode(participant));
    return 10;
  }
  const dds_entity_t topic = dds_create_topic(participant, &daisy_VehiclePose_desc, "daisy/vehicle/pose", NULL, NULL);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  const dds_entity_t reader = dds_create_reader(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  if (topic < 0 || reader < 0) {
    fprintf(stderr, "set-up failed: %s\n", dds_strretcode(topic < 0 ? topic : reader));
    return 10;
  }
  long received = 0;
  while (received < wanted && dds_time() < deadline) {
    void* samples[8] = {NULL};
    dds_sample_info_t infos[8];
    const dds_return_t n = dds_take(reader, samples, infos, 8, 8);
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const daisy_VehiclePose* pose = (const daisy_VehiclePose*)samples[i];
      if (received == 0)
        printf("first pose: vehicle_id %llu at (%.3f, %.3f, %.3f) m\n", (unsigned long long)pose->vehicle_id,
               pose->T_G_V.position_m[0], pose->T_G_V.position_m[1], pose->T_G_V.position_m[2]);
      ++received;
    }
    if (n > 0) dds_return_loan(reader, samples, n);
    else dds_sleepfor(DDS_MSECS(5));
  }
  dds_delete(participant);
  printf("RESULT poses %ld\n", received);
  return received >= wanted ? 0 : 1;
}
