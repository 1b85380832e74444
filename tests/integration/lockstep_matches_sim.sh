#!/usr/bin/env bash
# Lockstep over DDS, one process per vehicle, gives a timeseries.csv byte-identical to the
# in-process simulator's sampled model (same scenario, seed and options).
DOMAIN=${1:-31}
source "$(dirname "$0")/lib.sh"
SCEN="$SRC/scenarios/paper-closed-loop.yaml"
OPTS=(--duration 2.5 --seed 7)

"$BIN/bpe-sim" "$SCEN" --time-model sampled "${OPTS[@]}" --quiet --out "$WORK/sim" \
  >"$WORK/sim.out" 2>&1 || { cat "$WORK/sim.out"; fail "bpe-sim failed"; }
run_launch launch 90 "$SCEN" --mode lockstep "${OPTS[@]}" --domain "$DOMAIN" \
  --partition "$PARTITION" --out "$WORK/dds" --quiet
[ "$BG_RC" -eq 0 ] || { cat "$WORK/launch.out"; fail "bpe-launch exited $BG_RC"; }
cmp "$WORK/sim/timeseries.csv" "$WORK/dds/timeseries.csv" ||
  { diff <(head -5 "$WORK/sim/timeseries.csv") <(head -5 "$WORK/dds/timeseries.csv"); fail "timeseries.csv differ"; }
echo "OK: $(wc -l <"$WORK/dds/timeseries.csv") lines identical to bpe-sim"
