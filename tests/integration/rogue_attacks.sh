#!/usr/bin/env bash
# A rogue participant in a lockstep run of the paper's closed loop (60 s at 100 Hz: 6000 ticks,
# a few seconds of wall time, so that the world lives through the flood) runs every attack class
# at once (tests/integration/rogue.cpp): a forged finished clock, absurd clocks
# (t = 1e300, NaN, tick INT64_MAX, unknown state), commands at tick INT64_MAX, estimates with
# t = 1e200, seq jumps of 2^62 and 2^40 under stolen incarnations, replays under a fresh
# incarnation and alternating incarnations, and a flood of 1e5 statuses with distinct sender
# ids, with the world's and the monitor's resident memory (VmRSS before, peak VmHWM after).
# Shows: the run finishes (every process exits 0), its final err_p is within 1.5x of a clean
# run's (bpe-sim's sampled model, which lockstep reproduces byte for byte), and the boundary
# counted the rejects of every class (network.json). Oversize sequences are not attacked here:
# `bpe-rogue --attacks oversize` (an unbounded copy of the type, rogue.idl) makes Cyclone 0.10.2
# drop them on receipt ("deserialization failed"), but the lockstep run stalls right after (an
# open problem, see tests/integration/README.md); the bound check `fits` is exercised by
# tests/fuzz.
DOMAIN=${1:-41}
source "$(dirname "$0")/lib.sh"
SCEN="$SRC/scenarios/paper-closed-loop.yaml"
OPTS=(--duration 60 --seed 3)
"$BIN/bpe-sim" "$SCEN" --time-model sampled "${OPTS[@]}" --quiet --out "$WORK/clean" \
  >"$WORK/sim.out" 2>&1 || { cat "$WORK/sim.out"; fail "bpe-sim failed"; }
clean=$(final_metric "$WORK/clean/timeseries.csv" err_p)

start_bg rogue "$BIN/bpe-rogue" --domain "$DOMAIN" --partition "$PARTITION" --agents 4 \
  --rate 100 --last-tick 6000 --duration 150 --mode lockstep --flood-file "$WORK/flood" \
  --attacks basic,finish,clock,command,time,seqjump,replay,flood
start_bg launch "$BIN/bpe-launch" "$SCEN" --mode lockstep "${OPTS[@]}" --domain "$DOMAIN" \
  --partition "$PARTITION" --out "$WORK/out" --quiet --timeout 150

# VmRSS (or another field of /proc/PID/status, kB) of the run's process NAME (world, monitor),
# by the pid the launcher logs when it starts it.
rss() {
  local pid
  pid=$(sed -n "s/^ *started $1: pid \([0-9]*\)$/\1/p" "$WORK/out/logs/launcher.log" 2>/dev/null)
  [ -n "$pid" ] && awk -v f="${2:-VmRSS}:" '$1 == f {print $2}' "/proc/$pid/status" 2>/dev/null
}
# Once the world and the monitor run and the rogue has stolen headers from the run (the world
# has refused its first INT64_MAX command: the attacks on genuine data have begun; the flood,
# written in one go, holds the rogue's other attacks back until it is done): VmRSS before the
# flood; after it, the peak (VmHWM) seen while the flood is written and the processes run (the
# run may end before the flood does).
for _ in $(seq 300); do
  [ -n "$(rss world)" ] && [ -n "$(rss monitor)" ] &&
    grep -q "tick out of range" "$WORK/out/logs/world.log" 2>/dev/null && break
  sleep 0.1
done
world0=$(rss world); mon0=$(rss monitor)
world1=$world0; mon1=$mon0
touch "$WORK/flood"
for _ in $(seq 600); do
  w=$(rss world VmHWM); m=$(rss monitor VmHWM)
  [ -n "$w" ] && world1=$w
  [ -n "$m" ] && mon1=$m
  grep -q "flood done" "$WORK/rogue.out" && [ -z "$w" ] && break
  grep -q "flood done" "$WORK/rogue.out" && [ -n "$w" ] && { sleep 0.5; continue; }
  sleep 0.1
done
grep -q "flood done" "$WORK/rogue.out" || { cat "$WORK/rogue.out"; fail "the flood did not finish"; }
echo "world VmRSS ${world0:-?} kB before the flood, peak ${world1:-?} kB; monitor ${mon0:-?} -> ${mon1:-?} kB"
grep "flood done" "$WORK/rogue.out"

wait_bg launch 170
[ "$BG_RC" -eq 0 ] || { tail -30 "$WORK/launch.out"; fail "bpe-launch exited $BG_RC"; }
rows=$(($(wc -l <"$WORK/out/timeseries.csv") - 1))
[ "$rows" -eq 6001 ] || fail "the recording has $rows rows, not 6001 (ticks 0..6000)"
last=$(final_metric "$WORK/out/timeseries.csv" err_p)
echo "final err_p: $last under attack, $clean clean"
less_than "$last" "$(python3 -c "print(1.5 * $clean)")" || fail "err_p $last > 1.5 x clean $clean"
cmp -s "$WORK/clean/timeseries.csv" "$WORK/out/timeseries.csv" &&
  echo "timeseries.csv byte-identical to the clean run"
if [ -n "${world0:-}" ] && [ -n "${world1:-}" ] && [ -n "${mon0:-}" ] && [ -n "${mon1:-}" ]; then
  # The bpe tables are bounded; Cyclone's reader keeps one instance per forged id (instances are
  # not limited, docs/qos.md): at most 1 kB per forged id (100 MB) in either process.
  [ $((world1 - world0)) -lt 102400 ] || fail "the world grew by $((world1 - world0)) kB"
  [ $((mon1 - mon0)) -lt 102400 ] || fail "the monitor grew by $((mon1 - mon0)) kB"
else
  fail "world or monitor not found for the memory measurement"
fi
need=("unknown sender"                           # basic, the flood
      "non-finite number"                        # basic, NaN clock
      "bearing not a unit vector"                # basic
      "sequence number not increasing"           # replays with the genuine header
      "tick out of range"                        # INT64_MAX command and clock
      "time does not match the tick"             # t = 1e200, 1e300
      "state out of range"                       # clock state 7
      "sequence number jumps too far ahead"      # 2^62, 2^40
      "tick too far ahead of the receiver's own" # forged finish
      "incarnation change refused")              # fresh and alternating incarnations
require_rejects "$WORK/out/network.json" 1 "${need[@]}" ||
  fail "rejects not counted for every attack class"
echo OK
