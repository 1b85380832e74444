#!/bin/sh
# The entry point of every bpe container (installed as /usr/local/bin/bpe-entry by both images):
#   bpe-entry PROGRAM ARGS...
# With unicast discovery Cyclone DDS resolves its peers' names once, when its participant is
# created, and drops for good a name that does not resolve yet. So when BPE_WAIT_FOR lists host
# names (the other services of the run), this waits until each resolves, at most
# BPE_WAIT_TIMEOUT seconds (default 30; then it goes on, and the process's own --start-timeout
# decides), before it execs PROGRAM. Multicast discovery needs no wait (BPE_WAIT_FOR empty).
# When BPE_WAIT_RULES names a file (./bpe compose --faults: /run/bpe/rules-ready, on a tmpfs that
# each start of the container makes anew), it first waits until the file exists, at most
# BPE_WAIT_RULES_TIMEOUT seconds (default 120: at the first start, until every container of the
# run is up): ./bpe compose writes it into the container once the nftables rules of the fault
# schedule are in the container's network namespace, so that no incarnation of the process sends
# or receives a packet before them.
set -eu
[ $# -gt 0 ] || { echo "usage: bpe-entry PROGRAM ARGS..." >&2; exit 2; }
timeout=${BPE_WAIT_TIMEOUT:-30}
if [ -n "${BPE_WAIT_RULES:-}" ]; then
  start=$(date +%s)
  until [ -e "$BPE_WAIT_RULES" ]; do
    if [ $(($(date +%s) - start)) -ge "${BPE_WAIT_RULES_TIMEOUT:-120}" ]; then
      echo "bpe-entry: no $BPE_WAIT_RULES after ${BPE_WAIT_RULES_TIMEOUT:-120} s: starting $1" \
           "without the fault schedule's rules" >&2
      break
    fi
    sleep 0.05
  done
fi
if [ -n "${BPE_WAIT_FOR:-}" ]; then
  start=$(date +%s)
  for host in $BPE_WAIT_FOR; do
    until getent hosts "$host" >/dev/null 2>&1; do
      if [ $(($(date +%s) - start)) -ge "$timeout" ]; then
        echo "bpe-entry: $host does not resolve after ${timeout} s; starting $1 anyway" >&2
        break 2
      fi
      sleep 0.2
    done
  done
fi
exec "$@"
