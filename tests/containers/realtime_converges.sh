#!/usr/bin/env bash
# Real time at 100 Hz in containers converges on the paper's closed loop: final estimation and
# tracking errors within 2x of the lockstep run's (bpe-sim's, which the lockstep deployment
# matches bit for bit: lockstep_matches_sim.sh), plus a small absolute floor for noise.
DOMAIN=${1:-61}
source "$(dirname "$0")/lib.sh"
need_containers
SCEN="$SRC/scenarios/paper-closed-loop.yaml"
OPTS=(--rate 100 --duration 6)
sim_reference ls "$SCEN" "${OPTS[@]}"
compose_up realtime 90 "$SCEN" --out "$WORK/rt" --mode realtime --domain "$DOMAIN" "${OPTS[@]}"
show_run realtime
[ "$BG_RC" -eq 0 ] || fail "./bpe compose --up --mode realtime exited $BG_RC"
for col in err_p track_p; do
  ls=$(final_metric "$WORK/ls/timeseries.csv" "$col")
  rt=$(final_metric "$WORK/rt/timeseries.csv" "$col")
  first=$(first_metric "$WORK/rt/timeseries.csv" "$col")
  echo "$col: initial $first, final lockstep $ls, real time in containers $rt"
  less_than "$rt" "$(python3 -c "print(2 * $ls + 1e-3)")" || fail "$col real time $rt > 2 x lockstep $ls"
  less_than "$rt" "$first" || fail "$col did not decrease ($first -> $rt)"
done
echo OK
