#!/usr/bin/env bash
# Real time at 100 Hz on the wall clock converges on the paper's closed loop: final estimation
# and tracking errors within 2x of the lockstep run's (plus a small absolute floor for noise).
DOMAIN=${1:-32}
source "$(dirname "$0")/lib.sh"
SCEN="$SRC/scenarios/paper-closed-loop.yaml"
OPTS=(--rate 100 --duration 6)

run_launch lockstep 90 "$SCEN" --mode lockstep "${OPTS[@]}" --domain "$DOMAIN" \
  --partition "${PARTITION}_ls" --out "$WORK/ls" --quiet
[ "$BG_RC" -eq 0 ] || { cat "$WORK/lockstep.out"; fail "lockstep run exited $BG_RC"; }
run_launch realtime 60 "$SCEN" --mode realtime "${OPTS[@]}" --domain "$DOMAIN" \
  --partition "${PARTITION}_rt" --out "$WORK/rt" --quiet
[ "$BG_RC" -eq 0 ] || { cat "$WORK/realtime.out"; fail "real-time run exited $BG_RC"; }
for col in err_p track_p; do
  ls=$(final_metric "$WORK/ls/timeseries.csv" "$col")
  rt=$(final_metric "$WORK/rt/timeseries.csv" "$col")
  first=$(first_metric "$WORK/rt/timeseries.csv" "$col")
  echo "$col: initial $first, final lockstep $ls, real time $rt"
  less_than "$rt" "$(python3 -c "print(2 * $ls + 1e-3)")" || fail "$col real time $rt > 2 x lockstep $ls"
  less_than "$rt" "$first" || fail "$col did not decrease ($first -> $rt)"
done
python3 - "$WORK/rt/network.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
print("overruns:", j["totals"]["overruns"])
PY
echo OK
