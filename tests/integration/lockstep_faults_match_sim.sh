#!/usr/bin/env bash
# Lockstep over DDS, one process per vehicle, follows a fault schedule exactly as the in-process
# simulator's sampled model does: with loss, Gilbert-Elliott bursts, a partition, duplication,
# reordering, a follower's crash and restart and another follower's pause, timeseries.csv is
# byte-identical (the paper's closed loop, and the centralized observer hosted by bpe-leader).
DOMAIN=${1:-38}
source "$(dirname "$0")/lib.sh"
REORDER='  - {kind: reorder, from: 0.4, until: 2.6, p: 0.2, extra: 0.04}'
FAULTS="
faults:
  - {kind: loss, from: 0.3, until: 2.5, p: 0.2}
  - kind: burst_loss
    from: 0.5
    until: 2.5
    links: [[1, 2], [2, 1], [3, 4]]
    p_enter: 0.1
    p_leave: 0.3
    p_bad: 1
  - {kind: partition, from: 1.0, until: 1.3, groups: [[1, 2], [3, 4]]}
  - {kind: duplicate, from: 0.2, until: 2.8, p: 0.3}
$REORDER
  - {kind: crash, agent: 2, at: 1.5, restart: 2.0}
  - {kind: pause, agent: 3, from: 2.2, until: 2.5}
"
# A centralized leader that crashes and restarts while its estimator lags its agent (neighbour data
# takes two ticks or more): each of the two starts its new node at its own restart tick.
LEADER_FAULTS="
network: {neighbor: {latency: 0.03}}
faults:
  - {kind: loss, from: 0.3, until: 2.5, p: 0.2}
  - {kind: crash, agent: 1, at: 1.5, restart: 2.0}
"
CASES=(paper-closed-loop paper-centralized paper-centralized:leader)
for case in "${CASES[@]}"; do
  name=${case%%:*}
  BASE="$SRC/scenarios/$name.yaml"
  [ -f "$BASE" ] || fail "no $BASE"
  SCEN="$WORK/$name-faults.yaml"
  { cat "$BASE"; printf '%s' "$FAULTS"; } >"$SCEN"
  if [ "$case" != "$name" ]; then
    name=$name-leader-restart
    SCEN="$WORK/$name.yaml"
    { cat "$BASE"; printf '%s' "$LEADER_FAULTS"; } >"$SCEN"
  fi
  OPTS=(--duration 3 --seed 7)
  "$BIN/bpe-sim" "$SCEN" --time-model sampled "${OPTS[@]}" --quiet --out "$WORK/sim-$name" \
    >"$WORK/sim-$name.out" 2>&1 || { cat "$WORK/sim-$name.out"; fail "bpe-sim failed on $name"; }
  run_launch "launch-$name" 60 "$SCEN" --mode lockstep "${OPTS[@]}" --domain "$DOMAIN" \
    --partition "${PARTITION}_$RANDOM" --out "$WORK/dds-$name" --quiet
  [ "$BG_RC" -eq 0 ] || { cat "$WORK/launch-$name.out"; fail "bpe-launch exited $BG_RC on $name"; }
  SIM_CSV="$WORK/sim-$name/timeseries.csv"
  DDS_CSV="$WORK/dds-$name/timeseries.csv"
  if ! cmp -s "$SIM_CSV" "$DDS_CSV"; then
    # The first differing row, with the header, and what the processes said.
    line=$(cmp "$SIM_CSV" "$DDS_CSV" 2>&1 | sed -n 's/.* line \([0-9]*\).*/\1/p')
    echo "--- $name: first difference at line ${line:-?} (header, then bpe-sim, then lockstep)"
    head -1 "$SIM_CSV"
    [ -n "$line" ] && sed -n "${line}p" "$SIM_CSV" && sed -n "${line}p" "$DDS_CSV"
    echo "--- rows: bpe-sim $(wc -l <"$SIM_CSV"), lockstep $(wc -l <"$DDS_CSV")"
    for log in "$WORK/dds-$name"/logs/*.log; do
      echo "--- $(basename "$log") (warnings and errors)"
      grep -iE "warn|error|lost" "$log" | head -10
    done
    fail "$name: timeseries.csv differ"
  fi
  rows=$(($(wc -l <"$DDS_CSV") - 1))
  [ "$rows" -eq 301 ] || fail "$name: $rows rows, expected 301 (ticks 0..300)"
  # The schedule acted: agent 2 restarted (a new incarnation) at 1.5 s + 0.5 s = tick 200, and
  # the decentralized rows hold the estimates of the crashed and the paused agent (50 + 30 rows).
  restarted=agent-2
  [ "$case" != "${case%%:*}" ] && restarted=leader
  grep -q "restarted at tick 200" "$WORK/dds-$name/logs/$restarted.log" ||
    fail "$name: $restarted did not restart at tick 200"
  held=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == "held") c = i; next }
                  $c > 0 { ++n } END { print n + 0 }' "$DDS_CSV")
  expected_held=80
  [ "$name" = paper-centralized ] && expected_held=0  # the estimator (leader) was never down
  [ "$name" = paper-centralized-leader-restart ] && expected_held=50  # down over [1.5, 2) s
  [ "$held" -eq "$expected_held" ] || fail "$name: $held held rows, expected $expected_held"
  echo "OK $name: $rows rows with the fault schedule identical to bpe-sim ($held held)"
done
