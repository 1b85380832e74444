#!/usr/bin/env bash
# DDS Security (bpe-launch --secure): the paper's closed loop in lockstep with every process
# authenticated, access controlled and encrypted converges, and gives the same timeseries.csv,
# byte for byte, as a plain lockstep run and as bpe-sim; its recorder (an identity of its own)
# recorded it whole. The cost is printed (ticks/s).
DOMAIN=${1:-49}
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/secure_lib.sh"
SCEN="$SRC/scenarios/paper-closed-loop.yaml"
OPTS=(--duration 3 --seed 7)
"$BIN/bpe-sim" "$SCEN" --time-model sampled "${OPTS[@]}" --quiet --out "$WORK/sim" \
  >"$WORK/sim.out" 2>&1 || { cat "$WORK/sim.out"; fail "bpe-sim failed"; }
run_launch plain 90 "$SCEN" --mode lockstep "${OPTS[@]}" --domain "$DOMAIN" \
  --partition "${PARTITION}_plain" --out "$WORK/plain"
[ "$BG_RC" -eq 0 ] || { cat "$WORK/plain.out"; fail "plain run: bpe-launch exited $BG_RC"; }
# --secure without --security-dir: the launcher makes the credentials in <out>/security.
run_launch secure 120 "$SCEN" --mode lockstep "${OPTS[@]}" --domain "$DOMAIN" \
  --partition "${PARTITION}_secure" --out "$WORK/secure" --secure
[ "$BG_RC" -eq 0 ] || { cat "$WORK/secure.out"; fail "secure run: bpe-launch exited $BG_RC"; }
grep -q "^partition ${PARTITION}_secure$" "$WORK/secure/security/credentials.txt" ||
  fail "no credentials made for the run in $WORK/secure/security"
for p in world monitor record leader agent-2 agent-3 agent-4; do
  grep -q "DDS Security on: identity" "$WORK/secure/logs/$p.log" ||
    { tail -5 "$WORK/secure/logs/$p.log"; fail "$p did not run with DDS Security"; }
done
# The credentials grant the record partitions: the monitor's copies travel batched.
! grep -l "name no record partitions" "$WORK"/secure/logs/*.log ||
  fail "a process of the secure run has no record partitions in its permissions (unbatched)"
# The recorder, with an identity of its own, recorded the secure run whole.
"$BIN/bpe-bag" info "$WORK/secure/run.db3" >"$WORK/bag.out" 2>&1 ||
  { cat "$WORK/bag.out"; fail "bpe-bag info failed on the secure run's recording"; }
grep -q "^samples: *[1-9][0-9]* stored, 0 not stored" "$WORK/bag.out" &&
  ! grep -q "INCOMPLETE" "$WORK/bag.out" ||
  { cat "$WORK/bag.out"; fail "the secure run's recording is not complete"; }
cmp "$WORK/plain/timeseries.csv" "$WORK/secure/timeseries.csv" ||
  fail "secure and plain lockstep runs differ"
cmp "$WORK/sim/timeseries.csv" "$WORK/secure/timeseries.csv" || fail "secure run differs from bpe-sim"
first=$(first_metric "$WORK/secure/timeseries.csv" err_p)
last=$(final_metric "$WORK/secure/timeseries.csv" err_p)
echo "err_p: $first -> $last ($(wc -l <"$WORK/secure/timeseries.csv") lines identical to the plain run and bpe-sim)"
less_than "$last" "$(python3 -c "print(0.5 * $first)")" || fail "err_p did not converge"
echo "plain:  $(ticks_line "$WORK/plain/logs/world.log")"
echo "secure: $(ticks_line "$WORK/secure/logs/world.log")"
echo OK
