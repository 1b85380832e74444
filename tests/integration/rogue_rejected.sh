#!/usr/bin/env bash
# A rogue participant publishes bad samples (unknown sender, NaN, non-unit bearing, replayed
# seq) into a lockstep run: nothing crashes, the run still converges, and the receivers count the
# rejects (network.json, from every process's status and the monitor's own validator).
DOMAIN=${1:-34}
source "$(dirname "$0")/lib.sh"
SCEN="$SRC/scenarios/paper-closed-loop.yaml"
start_bg rogue "$BIN/bpe-rogue" --domain "$DOMAIN" --partition "$PARTITION" --agents 4 \
  --duration 20 --mode lockstep
# Slow the lockstep run down a little (many ticks) so that the rogue is there throughout.
run_launch launch 90 "$SCEN" --mode lockstep --duration 10 --domain "$DOMAIN" \
  --partition "$PARTITION" --out "$WORK/out" --quiet
[ "$BG_RC" -eq 0 ] || { cat "$WORK/launch.out"; fail "bpe-launch exited $BG_RC"; }
first=$(first_metric "$WORK/out/timeseries.csv" err_p)
last=$(final_metric "$WORK/out/timeseries.csv" err_p)
echo "err_p: $first -> $last"
less_than "$last" "$(python3 -c "print(0.1 * $first)")" || fail "err_p did not converge"
require_rejects "$WORK/out/network.json" 2 || fail "rejects not counted"
echo OK
