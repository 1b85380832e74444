#!/usr/bin/env bash
# The generated deployment of the 3-D ring of 10 vehicles (scenarios/ring10-bpe.yaml): 12
# containers (world, monitor, leader, 9 agents) on the run's own bridge network, in lockstep for
# 5 s, complete (every process exits 0) and give a timeseries.csv byte-identical to bpe-sim's
# with the same options. Most of its time is `up` of 12 containers on the vfs storage driver.
DOMAIN=${1:-113}
source "$(dirname "$0")/lib.sh"
need_containers
SCEN="$SRC/scenarios/ring10-bpe.yaml"
OPTS=(--seed 7 --duration 5)
sim_reference sim "$SCEN" "${OPTS[@]}"
compose_up ring10 240 "$SCEN" --out "$WORK/ring10" --domain "$DOMAIN" "${OPTS[@]}"
show_run ring10
[ "$BG_RC" -eq 0 ] || fail "ring10: ./bpe compose --up exited $BG_RC"
cmp "$WORK/sim/timeseries.csv" "$WORK/ring10/timeseries.csv" || {
  diff <(head -3 "$WORK/sim/timeseries.csv") <(head -3 "$WORK/ring10/timeseries.csv")
  fail "ring10: timeseries.csv differs from bpe-sim's"
}
echo "OK ring10: $(wc -l <"$WORK/ring10/timeseries.csv") lines identical to bpe-sim"
