#!/usr/bin/env bash
# The cost of DDS Security (bpe-launch --secure) in lockstep: ticks per second of the same
# scenario with and without, as bpe-world reports them (ticks / wall time from tick 0 to the
# last; discovery and the security handshakes come before tick 0 and are timed separately, from
# bpe-launch's start to the world's "starting", as "start s"; secure runs reuse credentials made
# once per scenario, whose making is timed on its own line). Plain and secure runs alternate
# (A B A B ...) so that both see the same machine load; the load average is printed.
# Documented in docs/benchmarks-distributed.md, "DDS Security". Measures, decides nothing.
# Usage: bench/secure.sh [BIN_DIR]   Environment: BENCH_SECURE_SCENARIOS (default the paper's
# closed loop), BENCH_SECURE_REPEAT=3, BENCH_SECURE_DURATION=10, BENCH_DOMAIN=52.
set -euo pipefail
SRC=$(cd "$(dirname "$0")/.." && pwd)
BIN=${1:-${BPE_BIN_DIR:-$SRC/build/release/bin}}
[ -x "$BIN/bpe-launch" ] || { echo "no $BIN/bpe-launch: build the project first" >&2; exit 2; }
export CYCLONEDDS_URI="file://$SRC/deploy/cyclonedds/loopback.xml"
DOMAIN=${BENCH_DOMAIN:-52}
REPEAT=${BENCH_SECURE_REPEAT:-3}
DUR=${BENCH_SECURE_DURATION:-10}
credentials=()
WORK=$(mktemp -d "${TMPDIR:-/tmp}/bpe-bench-secure.XXXXXX")
trap 'rm -rf "$WORK"' EXIT

echo "# DDS Security cost, $(date -u +%Y-%m-%dT%H:%MZ), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "| scenario | run | mode | ticks | wall s | ticks/s | start s | load (1 min) |"
echo "|---|---:|---|---:|---:|---:|---:|---:|"
for scen in ${BENCH_SECURE_SCENARIOS:-$SRC/scenarios/paper-closed-loop.yaml}; do
  name=$(basename "$scen" .yaml)
  cred="$WORK/cred-$name"
  c0=$(date +%s.%N)
  bash "$SRC/deploy/security/make-credentials.sh" --out "$cred" --partition "bench_sec_$name" \
    --domain "$DOMAIN" --scenario "$scen" >/dev/null
  cred_s=$(python3 -c "print(f'{$(date +%s.%N) - $c0:.2f}')")
  for ((r = 1; r <= REPEAT; r++)); do
    for mode in plain secure; do
      out="$WORK/$name-$r-$mode"
      extra=()
      part="bench_plain_$name"
      [ "$mode" = secure ] && extra=(--secure --security-dir "$cred") && part="bench_sec_$name"
      t0=$(date +%H:%M:%S.%N)
      "$BIN/bpe-launch" "$scen" --mode lockstep --duration "$DUR" --domain "$DOMAIN" \
        --partition "$part" --out "$out" --timeout 600 "${extra[@]}" \
        >"$out.log" 2>&1 || true
      line=$(grep -h "finished after" "$out/logs/world.log" 2>/dev/null || true)
      if [ -z "$line" ]; then echo "| $name | $r | $mode | failed | | | | |"; continue; fi
      python3 - "$name" "$r" "$mode" "$line" "$t0" "$out/logs/world.log" "$out/logs/world.log" <<'PY'
import re, sys
name, r, mode, line, t0 = sys.argv[1:6]
m = re.search(r"after (\d+) ticks in ([\d.]+) s \((\d+) ticks/s\)", line)
# Start: from bpe-launch's start to the world's "starting" line (every process up, handshakes done).
def tod(x):
    h, m, sec = x.split(":")
    return 3600 * int(h) + 60 * int(m) + float(sec)
start = ""
for l in open(sys.argv[7]):
    if ": starting" in l:
        start = f"{(tod(l[1:13]) - tod(t0[:15])) % 86400:.2f}"
        break
load = open("/proc/loadavg").read().split()[0]
print(f"| {name} | {r} | {mode} | {m.group(1)} | {float(m.group(2)):.2f} | {m.group(3)} | {start} | {load} |")
PY
    done
  done
  credentials+=("$name: make-credentials.sh $cred_s s")
done
echo
echo "Credentials (wall, once per deployment): ${credentials[*]}"

