/* Measures what a flood of forged status ids costs one status reader (docs/qos.md, "Measured: a
 * flood of forged status ids"): the status topic's QoS, with or without a 2 s DDS deadline, one
 * writer of N statuses with distinct sender ids, one reader printing every second what it took
 * (valid samples, invalid ones: instances released), its CPU time and VmRSS growth. Not built by
 * CMake; from the source tree, after a build:
 *   gcc -O2 -o /tmp/flood-measure tests/integration/rogue_flood_measure.c \
 *       build/release/idl/bpe.c -Ibuild/release/idl -lddsc
 *   export CYCLONEDDS_URI=file://$PWD/deploy/cyclonedds/loopback.xml
 *   /tmp/flood-measure r 30 1 & sleep 0.5; /tmp/flood-measure w 100000 1   # deadline 2 s
 *   /tmp/flood-measure r 30 0 & sleep 0.5; /tmp/flood-measure w 100000 0   # none (the QoS now)
 * DDS domain: $BPE_DOMAIN (default 86). */
#include <dds/dds.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#include "bpe.h"

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

static double cpu(void) {
  struct rusage u;
  getrusage(RUSAGE_SELF, &u);
  return (double)(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         (double)(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

static long rss_kb(void) {
  FILE* f = fopen("/proc/self/status", "r");
  char line[256];
  long v = 0;
  if (f == NULL) return 0;
  while (fgets(line, sizeof line, f) != NULL) {
    if (strncmp(line, "VmRSS:", 6) == 0) v = atol(line + 6);
  }
  fclose(f);
  return v;
}

int main(int argc, char** argv) {
  if (argc != 4 || (argv[1][0] != 'r' && argv[1][0] != 'w')) {
    fprintf(stderr, "usage: %s r SECONDS DEADLINE(0|1) | w COUNT DEADLINE(0|1)\n", argv[0]);
    return 2;
  }
  const int count = atoi(argv[2]), deadline = atoi(argv[3]);
  const char* d = getenv("BPE_DOMAIN");
  const dds_entity_t pp = dds_create_participant(d != NULL ? atoi(d) : 86, NULL, NULL);
  if (pp < 0) {
    fprintf(stderr, "dds_create_participant: %s\n", dds_strretcode(pp));
    return 1;
  }
  dds_qos_t* q = dds_create_qos();  // the status topic's (dds/src/qos.cpp)
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_destination_order(q, DDS_DESTINATIONORDER_BY_RECEPTION_TIMESTAMP);
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(1500));
  if (deadline) dds_qset_deadline(q, DDS_MSECS(2000));
  const dds_entity_t tp =
      dds_create_topic(pp, &bpe_idl_StatusMsg_desc, "bpe_flood_measure", q, NULL);
  if (argv[1][0] == 'w') {
    const dds_entity_t w = dds_create_writer(pp, tp, q, NULL);
    dds_sleepfor(DDS_SECS(1));  // discovery
    bpe_idl_StatusMsg m;
    memset(&m, 0, sizeof m);
    const double t0 = now();
    for (int i = 0; i < count; i++) {
      m.header.sender = 5000 + i;
      if (dds_write(w, &m) < 0) fprintf(stderr, "write %d failed\n", i);
    }
    printf("written %d in %.2f s\n", count, now() - t0);
    dds_sleepfor(DDS_SECS(2));
    dds_delete(pp);  // the writer leaves: its instances lose their only writer
    printf("writer deleted at %.2f s\n", now() - t0);
    return 0;
  }
  const dds_entity_t r = dds_create_reader(pp, tp, q, NULL);
  const dds_entity_t rc = dds_create_readcondition(r, DDS_ANY_STATE);
  const dds_entity_t ws = dds_create_waitset(pp);
  dds_waitset_attach(ws, rc, 0);
  void* s[64] = {0};
  dds_sample_info_t in[64];
  long valid = 0, invalid = 0;
  const double t0 = now(), c0 = cpu();
  const long r0 = rss_kb();
  double last = t0;
  while (now() - t0 < count) {
    dds_waitset_wait(ws, NULL, 0, DDS_MSECS(10));
    int n;
    do {
      s[0] = NULL;
      n = dds_take(r, s, in, 64, 64);
      for (int i = 0; i < n; i++) {
        if (in[i].valid_data) {
          valid++;
        } else {
          invalid++;
        }
      }
      if (n > 0) dds_return_loan(r, s, n);
    } while (n == 64);
    if (now() - last >= 1.0) {
      last = now();
      printf("t %.1f s: valid %ld, invalid %ld, cpu %.2f s, VmRSS +%ld kB\n", last - t0, valid,
             invalid, cpu() - c0, rss_kb() - r0);
      fflush(stdout);
    }
  }
  return 0;
}
