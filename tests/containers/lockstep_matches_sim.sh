#!/usr/bin/env bash
# The generated deployment of the paper's closed loop in lockstep, one container per process on
# the run's own bridge network, gives a timeseries.csv byte-identical to bpe-sim's with the same
# options: with unicast discovery (peers by service name, internal network) and with multicast.
# The monitor's container plots too (gnuplot in the runtime image): errors.png is a PNG.
DOMAIN=${1:-60}
source "$(dirname "$0")/lib.sh"
need_containers
SCEN="$SRC/scenarios/paper-closed-loop.yaml"
OPTS=(--seed 7)
sim_reference sim "$SCEN" "${OPTS[@]}"
for discovery in unicast multicast; do
  compose_up "$discovery" 120 "$SCEN" --out "$WORK/$discovery" --discovery "$discovery" \
    --domain "$DOMAIN" "${OPTS[@]}"
  show_run "$discovery"
  [ "$BG_RC" -eq 0 ] || fail "$discovery: ./bpe compose --up exited $BG_RC"
  cmp "$WORK/sim/timeseries.csv" "$WORK/$discovery/timeseries.csv" || {
    diff <(head -3 "$WORK/sim/timeseries.csv") <(head -3 "$WORK/$discovery/timeseries.csv")
    fail "$discovery: timeseries.csv differs from bpe-sim's"
  }
  echo "OK $discovery: $(wc -l <"$WORK/$discovery/timeseries.csv") lines identical to bpe-sim"
done
png=$WORK/unicast/errors.png
[ "$(head -c 4 "$png" 2>/dev/null | tail -c 3)" = PNG ] ||
  { cat "$WORK/unicast/gnuplot.log" 2>/dev/null; fail "no errors.png from the monitor's container"; }
echo "OK the monitor's container plotted: $(ls "$WORK/unicast"/*.png | wc -l) PNG files"
# Nothing of the runs is left behind (compose.py removed the containers and the network).
left=$(docker ps -aq --filter "label=com.docker.compose.project=bpetestlockstepmatchessimunicast")
[ -z "$left" ] || fail "containers left: $left"
echo OK
