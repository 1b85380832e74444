#!/usr/bin/env bash
# The monitor's CPU time over a real-time run with the live dashboard, without a browser and
# with one attached (headless Chromium showing the live page, plus a second client on
# /api/events), A/B alternated: bench/dashboard_cost.sh [REPEATS] [DURATION_S] [DOMAIN].
# CLIENTS=curl: two clients on /api/events and no browser (the server's own cost).
# THREADS=1: also the monitor's CPU by thread (stderr), the largest first.
# Prints per run the monitor's user+system CPU seconds (from /proc, read when the run is over)
# and the ratio of the medians. docs/benchmarks-distributed.md has the figures.
set -u
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=${BPE_BIN_DIR:-$ROOT/build/release/bin}
REPEATS=${1:-3}
DUR=${2:-10}
DOMAIN=${3:-71}
export CYCLONEDDS_URI="file://$ROOT/deploy/cyclonedds/loopback.xml"
command -v chromium >/dev/null || { echo "chromium is not installed"; exit 77; }
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
TICKS=$(getconf CLK_TCK)

one() {  # one run; $1 = with browser (1) or not (0); prints the monitor's CPU seconds
  local with=$1 log="$WORK/run.log"
  setsid "$BIN/bpe-launch" "$ROOT/scenarios/paper-closed-loop.yaml" --mode realtime --rate 100 \
    --duration "$DUR" --domain "$DOMAIN" --partition "dashcost_$$" --out "$WORK/out" \
    --dashboard 0 --dashboard-linger 5 --timeout 120 >"$log" 2>&1 &
  local launch=$! port="" pid="" browser="" sse=""
  for _ in $(seq 1 300); do
    port=$(grep -o 'dashboard: http://127.0.0.1:[0-9]*' "$log" | head -1 | sed 's/.*://')
    [ -n "$port" ] && break; sleep 0.1
  done
  pid=$(grep -o 'started monitor: pid [0-9]*' "$log" | awk '{print $4}')
  if [ "$with" = 1 ] && [ "${CLIENTS:-}" = curl ]; then
    setsid curl -sN "http://127.0.0.1:$port/api/events" >/dev/null 2>&1 &
    browser=$!
    setsid curl -sN "http://127.0.0.1:$port/api/events" >/dev/null 2>&1 &
    sse=$!
  elif [ "$with" = 1 ]; then
    setsid chromium --headless --no-sandbox --disable-gpu --user-data-dir="$WORK/chr" \
      --remote-debugging-port=0 "http://127.0.0.1:$port/" >/dev/null 2>&1 &
    browser=$!
    setsid curl -sN "http://127.0.0.1:$port/api/events" >/dev/null 2>&1 &
    sse=$!
  fi
  local cpu=""
  for _ in $(seq 1 $(( (DUR + 60) * 10 ))); do
    if grep -q 'dashboard: serving the final state' "$log"; then
      cpu=$(awk -v t="$TICKS" '{print ($14 + $15) / t}' "/proc/$pid/stat")
      # Where it went, by thread (THREADS=1): the main loop is the thread named like the
      # process; Cyclone's are recv, recvUC, tev, dq.builtins, gc; the server's are unnamed
      # (they inherit the main thread's name, so they show beside it with their own ids).
      if [ -n "${THREADS:-}" ]; then
        for t in /proc/"$pid"/task/*; do
          awk -v t="$TICKS" -v id="${t##*/}" '{ sub(/^[^(]*\(/, ""); n = $0; sub(/\).*/, "", n);
            sub(/^[^)]*\) /, ""); printf "    thread %s %-14s %.2f s\n", id, n, ($12 + $13) / t }' \
            "$t/stat"
        done | sort -k4 -nr | head -8 >&2
      fi
      break
    fi
    sleep 0.1
  done
  [ -n "$browser" ] && kill -TERM -- "-$browser" 2>/dev/null
  [ -n "$sse" ] && kill -TERM -- "-$sse" 2>/dev/null
  kill -TERM -- "-$launch" 2>/dev/null; wait "$launch" 2>/dev/null
  echo "${cpu:-nan}"
}

a=(); b=()
for r in $(seq 1 "$REPEATS"); do
  x=$(one 0); y=$(one 1)
  echo "run $r: without browser ${x} s, with browser ${y} s (monitor CPU, ${DUR} s at 100 Hz)"
  a+=("$x"); b+=("$y")
done
python3 - "${a[*]}" "${b[*]}" <<'PY'
import statistics, sys
a = [float(x) for x in sys.argv[1].split()]; b = [float(x) for x in sys.argv[2].split()]
ma, mb = statistics.median(a), statistics.median(b)
print(f"median monitor CPU: without {ma:.3f} s, with browser {mb:.3f} s, ratio {mb / ma:.3f}")
PY
