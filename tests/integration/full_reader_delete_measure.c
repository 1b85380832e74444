/* Measures how long deleting a lockstep estimate reader takes once it has stopped taking while a
 * remote writer goes on sending (docs/qos.md, "Deleting a full reader"). Two processes:
 *   r PARTITION TAKE IDLE: a reader with the lockstep reader QoS (KEEP_ALL, 16384 samples per
 *     instance) of PARTITION.estimate.*, that takes for TAKE seconds, idles for IDLE seconds
 *     (its history fills), then deletes the reader and the participant, printing how long each
 *     took;
 *   w PARTITION SECONDS: a writer with the lockstep writer QoS of estimates of agent 0 into
 *     PARTITION.estimate.0, as fast as it can for SECONDS.
 * Not built by CMake; from the source tree, after a build:
 *   gcc -O2 -o /tmp/full-reader tests/integration/full_reader_delete_measure.c \
 *       build/release/idl/bpe.c -Ibuild/release/idl -lddsc
 *   export CYCLONEDDS_URI=file://$PWD/deploy/cyclonedds/loopback.xml
 *   /tmp/full-reader r fr 1 6 & sleep 0.3; /tmp/full-reader w fr 20
 * DDS domain: $BPE_DOMAIN (default 101). */
#include <dds/dds.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bpe.h"

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

int main(int argc, char** argv) {
  if (argc < 4 || (argv[1][0] != 'r' && argv[1][0] != 'w') || (argv[1][0] == 'r' && argc != 5)) {
    fprintf(stderr, "usage: %s r PARTITION TAKE IDLE | w PARTITION SECONDS\n", argv[0]);
    return 2;
  }
  const char* d = getenv("BPE_DOMAIN");
  const dds_entity_t pp = dds_create_participant(d != NULL ? atoi(d) : 101, NULL, NULL);
  if (pp < 0) {
    fprintf(stderr, "dds_create_participant: %s\n", dds_strretcode(pp));
    return 1;
  }
  dds_qos_t* q = dds_create_qos(); /* the lockstep data topics' (dds/src/qos.cpp) */
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_destination_order(q, DDS_DESTINATIONORDER_BY_RECEPTION_TIMESTAMP);
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 256);
  dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_LAST, 256, DDS_LENGTH_UNLIMITED,
                              DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  const dds_entity_t tp = dds_create_topic(pp, &bpe_idl_EstimateMsg_desc, "bpe_estimate", q, NULL);
  char part[256];
  dds_qos_t* gq = dds_create_qos();
  if (argv[1][0] == 'w') {
    snprintf(part, sizeof part, "%s.estimate.0", argv[2]);
    const char* names[] = {part};
    dds_qset_partition(gq, 1, names);
    dds_qset_writer_data_lifecycle(q, false);
    const dds_entity_t wr = dds_create_writer(dds_create_publisher(pp, gq, NULL), tp, q, NULL);
    dds_sleepfor(DDS_MSECS(500)); /* discovery */
    bpe_idl_EstimateMsg m;
    memset(&m, 0, sizeof m);
    const double t0 = now();
    long n = 0, failed = 0;
    while (now() - t0 < atof(argv[3])) {
      m.header.seq = (uint64_t)n;
      m.tick = n;
      if (dds_write(wr, &m) < 0) {
        ++failed;
      } else {
        ++n;
      }
    }
    printf("written %ld, failed %ld\n", n, failed);
  } else {
    snprintf(part, sizeof part, "%s.estimate.*", argv[2]);
    const char* names[] = {part};
    dds_qset_partition(gq, 1, names);
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
    dds_qset_resource_limits(q, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED, 16384);
    const dds_entity_t rd = dds_create_reader(dds_create_subscriber(pp, gq, NULL), tp, q, NULL);
    void* samples[64] = {0};
    dds_sample_info_t infos[64];
    const double t0 = now();
    long taken = 0;
    while (now() - t0 < atof(argv[3])) {
      samples[0] = NULL;
      const dds_return_t n = dds_take(rd, samples, infos, 64, 64);
      if (n > 0) {
        taken += n;
        dds_return_loan(rd, samples, n);
      } else {
        dds_sleepfor(DDS_MSECS(1));
      }
    }
    printf("taken %ld in %s s; idle for %s s\n", taken, argv[3], argv[4]);
    fflush(stdout);
    dds_sleepfor(DDS_SECS(atoi(argv[4])));
    double t1 = now();
    dds_delete(rd);
    printf("reader deleted in %.3f s\n", now() - t1);
    t1 = now();
    dds_delete(pp);
    printf("participant deleted in %.3f s\n", now() - t1);
  }
  return 0;
}
