#!/usr/bin/env bash
# Lockstep over DDS, one process per vehicle, gives a timeseries.csv byte-identical to the
# in-process simulator's sampled model (same scenario, seed and options): the paper's closed
# loop, the centralized observer (estimator hosted by bpe-leader), and the closed loop over
# emulated 20% loss and 50 ms latency.
DOMAIN=${1:-31}
source "$(dirname "$0")/lib.sh"
for name in paper-closed-loop paper-centralized paper-closed-loop-lossy; do
  SCEN="$SRC/scenarios/$name.yaml"
  [ -f "$SCEN" ] || { echo "skip $name: no $SCEN"; continue; }
  OPTS=(--duration 2.5 --seed 7)
  "$BIN/bpe-sim" "$SCEN" --time-model sampled "${OPTS[@]}" --quiet --out "$WORK/sim-$name" \
    >"$WORK/sim-$name.out" 2>&1 || { cat "$WORK/sim-$name.out"; fail "bpe-sim failed on $name"; }
  run_launch "launch-$name" 90 "$SCEN" --mode lockstep "${OPTS[@]}" --domain "$DOMAIN" \
    --partition "${PARTITION}_$RANDOM" --out "$WORK/dds-$name" --quiet
  [ "$BG_RC" -eq 0 ] || { cat "$WORK/launch-$name.out"; fail "bpe-launch exited $BG_RC on $name"; }
  cmp "$WORK/sim-$name/timeseries.csv" "$WORK/dds-$name/timeseries.csv" || {
    diff <(head -5 "$WORK/sim-$name/timeseries.csv") <(head -5 "$WORK/dds-$name/timeseries.csv")
    fail "$name: timeseries.csv differ"
  }
  echo "OK $name: $(wc -l <"$WORK/dds-$name/timeseries.csv") lines identical to bpe-sim"
done
