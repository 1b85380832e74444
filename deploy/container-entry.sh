#!/bin/sh
# The entry point of every bpe container (installed as /usr/local/bin/bpe-entry by both images):
#   bpe-entry PROGRAM ARGS...
# With unicast discovery Cyclone DDS resolves its peers' names once, when its participant is
# created, and drops for good a name that does not resolve yet. So when BPE_WAIT_FOR lists host
# names (the other services of the run), this waits until each resolves, at most
# BPE_WAIT_TIMEOUT seconds (default 30; then it goes on, and the process's own --start-timeout
# decides), before it execs PROGRAM. Multicast discovery needs no wait (BPE_WAIT_FOR empty).
set -eu
[ $# -gt 0 ] || { echo "usage: bpe-entry PROGRAM ARGS..." >&2; exit 2; }
timeout=${BPE_WAIT_TIMEOUT:-30}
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
