#!/usr/bin/env bash
# A rogue participant in a lockstep run of the paper's closed loop (60 s at 100 Hz: 6000 ticks,
# a few seconds of wall time) runs every attack class but the status flood
# at once (tests/integration/rogue.cpp): a forged finished clock, absurd clocks
# (t = 1e300, NaN, tick INT64_MAX, unknown state), commands at tick INT64_MAX, estimates with
# t = 1e200, seq jumps of 2^62 and 2^40 under stolen incarnations (on fresh estimates, at a tick
# the vehicles judge), replays of genuine estimates, and replays under a fresh incarnation
# (alternating between two) that go to the monitor, whose boundary keeps the whole run.
# Shows: the run finishes (every process exits 0), its final err_p is within 1.5x of a clean
# run's (bpe-sim's sampled model, which lockstep reproduces byte for byte), and the boundary
# counted the rejects of every class (network.json). The status flood and oversize sequences
# are attacked in rogue_flood.sh (a run of their own, so that this one stays short); the bound
# check `fits` is exercised by tests/fuzz.
DOMAIN=${1:-41}
source "$(dirname "$0")/lib.sh"
SCEN="$SRC/scenarios/paper-closed-loop.yaml"
OPTS=(--duration 60 --seed 3)
"$BIN/bpe-sim" "$SCEN" --time-model sampled "${OPTS[@]}" --quiet --out "$WORK/clean" \
  >"$WORK/sim.out" 2>&1 || { cat "$WORK/sim.out"; fail "bpe-sim failed"; }
clean=$(final_metric "$WORK/clean/timeseries.csv" err_p)

start_bg rogue "$BIN/bpe-rogue" --domain "$DOMAIN" --partition "$PARTITION" --agents 4 \
  --rate 100 --last-tick 6000 --duration 150 --mode lockstep \
  --attacks basic,finish,clock,command,time,seqjump,replay
start_bg launch "$BIN/bpe-launch" "$SCEN" --mode lockstep "${OPTS[@]}" --domain "$DOMAIN" \
  --partition "$PARTITION" --out "$WORK/out" --quiet --timeout 150

wait_bg launch 170
[ "$BG_RC" -eq 0 ] || { tail -30 "$WORK/launch.out"; fail "bpe-launch exited $BG_RC"; }
rows=$(($(wc -l <"$WORK/out/timeseries.csv") - 1))
[ "$rows" -eq 6001 ] || fail "the recording has $rows rows, not 6001 (ticks 0..6000)"
last=$(final_metric "$WORK/out/timeseries.csv" err_p)
echo "final err_p: $last under attack, $clean clean"
less_than "$last" "$(python3 -c "print(1.5 * $clean)")" || fail "err_p $last > 1.5 x clean $clean"
cmp -s "$WORK/clean/timeseries.csv" "$WORK/out/timeseries.csv" &&
  echo "timeseries.csv byte-identical to the clean run"
need=("unknown sender"                           # basic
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
