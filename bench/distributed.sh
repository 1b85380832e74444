#!/usr/bin/env bash
# Benchmarks of the distributed runtime on this machine (documented in
# docs/benchmarks-distributed.md; measures, decides nothing):
#   1. lockstep ticks per second for 4, 8, 16 and 32 agent processes (ring scenarios generated
#      on the fly), as reported by bpe-world (ticks / wall time from tick 0 to the last), with
#      each process's CPU and wake-ups per tick (bpe-launch's wait4 figures in launcher.log) and
#      the machine's UDP datagrams per tick (/proc/net/snmp);
#   2. real time at 50 Hz: the share of ticks overrun for growing numbers of agent processes
#      (BENCH_RT_REPEAT runs of each: runs of the same n differ widely near the limit), and the
#      largest number whose every run had under 1% overrun;
#   3. ddsperf ping-pong round trip over the same loopback configuration, as the floor.
# Usage: bench/distributed.sh [BIN_DIR]   (default build/release/bin; needs bpe-launch & co.)
# Environment: BENCH_LOCKSTEP_AGENTS="4 8 16 32", BENCH_RT_AGENTS="4 8 16 24 32 40 48 56",
#              BENCH_RT_SECONDS=10, BENCH_RT_REPEAT=1, BENCH_DOMAIN=60,
#              BENCH_RT_LAUNCH_ARGS="" (more bpe-launch options of the real-time runs, e.g.
#              --no-record).
set -euo pipefail
SRC=$(cd "$(dirname "$0")/.." && pwd)
BIN=${1:-${BPE_BIN_DIR:-$SRC/build/release/bin}}
[ -x "$BIN/bpe-launch" ] || { echo "no $BIN/bpe-launch: build the project first" >&2; exit 2; }
export CYCLONEDDS_URI="file://$SRC/deploy/cyclonedds/loopback.xml"
DOMAIN=${BENCH_DOMAIN:-60}
WORK=$(mktemp -d "${TMPDIR:-/tmp}/bpe-bench.XXXXXX")
trap 'rm -rf "$WORK"' EXIT

# ring N RATE DURATION FILE: n vehicles on a ring with chords, each on its own circle (every
# bearing PE), decentralized observer on the prescribed motion. It measures throughput, not
# accuracy: the motions are not tuned for the observer.
ring() {
  python3 - "$@" <<'PY'
import math, sys
n, rate, dur, path = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
R = max(4.0, 1.2 * n / math.pi)  # neighbours about 2.4 apart
out = [f"name: ring{n}-bench", f'description: "benchmark ring of {n} vehicles"', "dimension: 3",
       "motion: prescribed", "agents:"]
for i in range(n):
    a = 2 * math.pi * i / n
    c = [R * math.cos(a), R * math.sin(a), 1.0 if i % 2 else -1.0]
    w = 3.0 + 0.37 * (i % 7)
    out += [f"  - id: {i + 1}",
            f"    estimate: {{p: [{c[0]:.4f}, {c[1] + 0.3:.4f}, {c[2]:.4f}], v: [0, 0, 0]}}",
            "    trajectory:",
            f"      - circle: {{center: [{c[0]:.4f}, {c[1]:.4f}, {c[2]:.4f}], radius: 0.5, omega: {w:.3f}, "
            f"phase: {0.7 * i:.3f}, axis1: [1, 0, 0], axis2: [0, {0.6 if i % 2 else -0.6}, 0.8]}}"]
# A ring with chords to the second neighbour: 2n edges, every vehicle with four neighbours.
edges = []
for i in range(n):
    for k in (1, 2):
        e = (i + 1, (i + k) % n + 1)
        if e[0] != e[1] and e not in edges and e[::-1] not in edges:
            edges.append(e)
out.append("edges:")
out += [f"  - [{a}, {b}]" for a, b in edges]
out += ["leader: 1", "pe_edges: [" + ", ".join(f"[{a}, {b}]" for a, b in edges) + "]",
        "observer:", "  kind: decentralized", "  edge: {kappa: 10, M0: 100, Q: 10, S: 0.01}",
        "  kappa_o1: 10", "  kappa_o2: 5", "controller: {kp: 5, kv: 2}",
        "sensing:", f"  rate: {rate}", "  noise: {sigma: 0.02, enabled: true}",
        "time_model: sampled", f"duration: {dur}", "seed: 1"]
open(path, "w").write("\n".join(out) + "\n")
PY
}

echo "# bpe distributed benchmarks, $(date -u +%Y-%m-%dT%H:%MZ), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "## Lockstep (100 Hz scenario, ticks per second of wall clock)"
echo
echo "Per tick and process (whole run, start and shutdown included): CPU user and system us,"
echo "wake-ups (voluntary context switches, from bpe-launch's wait4); UDP datagrams sent per tick"
echo "on the whole machine (/proc/net/snmp, so other work adds to it)."
echo
echo "| agents | ticks | wall s | ticks/s | world us u+s, wake | monitor | each agent (mean) | datagrams/tick |"
echo "|---:|---:|---:|---:|---:|---:|---:|---:|"
udp_out() { awk '/^Udp:/ { if (h) { print $5; exit } h = 1 }' /proc/net/snmp; }
for n in ${BENCH_LOCKSTEP_AGENTS:-4 8 16 32}; do
  ticks=$((n <= 8 ? 4000 : (n <= 16 ? 2000 : 1000)))
  ring "$n" 100 "$(python3 -c "print($ticks / 100)")" "$WORK/ring$n.yaml"
  udp0=$(udp_out)
  "$BIN/bpe-launch" "$WORK/ring$n.yaml" --mode lockstep --domain "$DOMAIN" \
    --partition "bench_ls_$n" --out "$WORK/ls$n" --timeout 600 >"$WORK/ls$n.out" 2>&1 || true
  udp1=$(udp_out)
  line=$(grep -h "finished after" "$WORK/ls$n/logs/world.log" || true)
  if [ -z "$line" ]; then echo "| $n | failed | | | | | | |"; continue; fi
  python3 - "$n" "$line" "$WORK/ls$n/logs/launcher.log" "$((udp1 - udp0))" <<'PY'
import re, sys
n = int(sys.argv[1])
m = re.search(r"after (\d+) ticks in ([\d.]+) s \((\d+) ticks/s\)", sys.argv[2])
ticks = int(m.group(1))
use = {}
for l in open(sys.argv[3]):
    r = re.match(r"\s+(\S+) cpu ([\d.]+) \+ ([\d.]+) s .*?, (\d+) wake-ups", l)
    if r:
        use[r.group(1)] = (float(r.group(2)), float(r.group(3)), int(r.group(4)))
def cell(names):
    names = [x for x in names if x in use]
    if not names:
        return "?"
    u = sum(use[x][0] for x in names) / len(names) / ticks * 1e6
    s = sum(use[x][1] for x in names) / len(names) / ticks * 1e6
    w = sum(use[x][2] for x in names) / len(names) / ticks
    return f"{u:.0f}+{s:.0f}, {w:.1f}"
agents = ["leader"] + [f"agent-{i}" for i in range(2, n + 1)]
print(f"| {n} | {ticks} | {float(m.group(2)):.2f} | {m.group(3)} | {cell(['world'])} | "
      f"{cell(['monitor'])} | {cell(agents)} | {int(sys.argv[4]) / ticks:.1f} |")
PY
done
echo
RT_S=${BENCH_RT_SECONDS:-10}
echo "## Real time at 50 Hz ($RT_S s per run; overrun = ticks started after the next tick was due)"
echo
echo "| agents | processes | run | ticks overrun (all processes) | overrun % | final err_p (not tuned) |"
echo "|---:|---:|---:|---:|---:|---:|"
best=0
for n in ${BENCH_RT_AGENTS:-4 8 16 24 32 40 48 56}; do
  ring "$n" 50 "$RT_S" "$WORK/rt$n.yaml"
  all_under=1
  for r in $(seq 1 "${BENCH_RT_REPEAT:-1}"); do
    rm -rf "$WORK/rt$n"
    "$BIN/bpe-launch" "$WORK/rt$n.yaml" --mode realtime --quiet --domain "$DOMAIN" \
      --partition "bench_rt_${n}_$r" --out "$WORK/rt$n" \
      ${BENCH_RT_LAUNCH_ARGS:-} >"$WORK/rt$n.out" 2>&1 || true
    if [ ! -f "$WORK/rt$n/network.json" ]; then echo "| $n | | $r | failed | | |"; all_under=0; continue; fi
    pct=$(python3 - "$n" "$RT_S" "$WORK/rt$n/network.json" "$WORK/rt$n/timeseries.csv" "$r" 2>"$WORK/pct" <<'PY'
import csv, json, sys
n, secs = int(sys.argv[1]), float(sys.argv[2])
j = json.load(open(sys.argv[3]))
over = sum(p["overruns"] for p in j["processes"] if p["role"] in ("agent", "leader", "world"))
ticks = (n + 1) * (secs * 50 + 1)
rows = list(csv.DictReader(open(sys.argv[4])))
pct = 100.0 * over / ticks
print(f"| {n} | {n + 2} | {sys.argv[5]} | {over} | {pct:.2f} | {float(rows[-1]['err_p']):.3g} |")
print(pct, file=sys.stderr)
PY
    )
    echo "$pct"
    python3 -c "import sys; sys.exit(0 if float(open('$WORK/pct').read()) < 1.0 else 1)" || all_under=0
  done
  [ "$all_under" -eq 1 ] && best=$n
done
echo
echo "Largest number of agent processes at 50 Hz with under 1% of ticks overrun in every one of" \
  "its ${BENCH_RT_REPEAT:-1} run(s): **$best**"
echo
echo "## ddsperf ping-pong over the loopback configuration (the floor)"
echo
timeout 12 ddsperf -D 10 -i $DOMAIN pong >"$WORK/pong.out" 2>&1 &
pong=$!
sleep 0.5
timeout 12 ddsperf -D 8 -i $DOMAIN ping >"$WORK/ping.out" 2>&1 || true
kill "$pong" 2>/dev/null || true; wait "$pong" 2>/dev/null || true
grep -E "mean .* 50% .* 99%" "$WORK/ping.out" | tail -3 | sed 's/^/    /'
echo
echo "(round-trip times of a 12-byte sample: ping -> pong -> ping, one participant each)"
