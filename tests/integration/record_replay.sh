#!/usr/bin/env bash
# bpe-record, started by bpe-launch by default, records a lockstep run (the closed loop over
# emulated loss and latency) into run.db3; the database is readable with the sqlite3 shell;
# `bag info` lists its topics; replaying it with the run's own settings gives a timeseries.csv
# byte-identical to the run's, also with other controller gains (the observers predict with the
# recorded inputs); replaying it into the other observer works and `compare` puts both
# side by side; a truncated copy is refused with a clear error; `bag play` into another partition
# gives a monitor started there the run's timeseries.csv, at the recorded pace and at full speed.
DOMAIN=${1:-65}
source "$(dirname "$0")/lib.sh"
SCEN="$SRC/scenarios/paper-closed-loop-lossy.yaml"
OPTS=(--duration 2.5 --seed 7)
run_launch launch 90 "$SCEN" --mode lockstep "${OPTS[@]}" --domain "$DOMAIN" \
  --partition "${PARTITION}_$RANDOM" --out "$WORK/run" --quiet
[ "$BG_RC" -eq 0 ] || { cat "$WORK/launch.out"; fail "bpe-launch exited $BG_RC"; }
DB="$WORK/run/run.db3"
[ -f "$DB" ] || fail "no $DB"
[ ! -e "$DB-wal" ] || fail "a finished recording left its -wal file"
grep -q "record: .* samples" "$WORK/run/logs/record.log" || { cat "$WORK/run/logs/record.log"; fail "no recorder summary"; }

# The sqlite3 shell alone reads it: metadata, and every topic of the run.
if command -v sqlite3 >/dev/null; then
  [ "$(sqlite3 "$DB" "SELECT value FROM metadata WHERE key = 'complete'")" = 1 ] ||
    fail "metadata: complete is not 1"
  [ "$(sqlite3 "$DB" "SELECT value FROM metadata WHERE key = 'failed'")" = 0 ] ||
    fail "samples not stored"
  topics=$(sqlite3 "$DB" "SELECT COUNT(DISTINCT topic_id) FROM samples")
  [ "$topics" -eq 6 ] || fail "$topics topics recorded, expected 6"
  # 4 agents, ticks 0..250: every sensing sample of the world.
  sensing=$(sqlite3 "$DB" "SELECT COUNT(*) FROM samples s JOIN topics t ON t.id = s.topic_id
                           WHERE t.name = 'bpe_sensing' AND s.sender = 1000")
  [ "$sensing" -eq 1004 ] || fail "$sensing sensing samples, expected 4 x 251"
fi

"$BIN/bpe-bag" info "$DB" >"$WORK/info.out" 2>&1 || { cat "$WORK/info.out"; fail "bag info failed"; }
for t in bpe_sensing bpe_estimate bpe_command bpe_truth bpe_clock bpe_status; do
  grep -q "^  $t " "$WORK/info.out" || { cat "$WORK/info.out"; fail "bag info: no $t"; }
done
grep -q "INCOMPLETE" "$WORK/info.out" && fail "bag info calls a finished recording incomplete"

# Replay with the run's own settings: the same estimates, bit for bit.
"$BIN/bpe-bag" replay "$DB" --out "$WORK/replay" --quiet >"$WORK/replay.out" 2>&1 ||
  { cat "$WORK/replay.out"; fail "replay failed"; }
cmp "$WORK/run/timeseries.csv" "$WORK/replay/timeseries.csv" || {
  diff <(head -5 "$WORK/run/timeseries.csv") <(head -5 "$WORK/replay/timeseries.csv")
  fail "the replay's timeseries.csv differs from the run's"
}
[ -f "$WORK/replay/summary.json" ] || fail "the replay wrote no summary.json"
# The observers predict with the recorded inputs (the motion's), not their controllers': other
# controller gains change no estimate.
"$BIN/bpe-bag" replay "$DB" --set controller.kp=7 --set controller.kv=0.5 --out "$WORK/gains" \
  --quiet >"$WORK/gains.out" 2>&1 || { cat "$WORK/gains.out"; fail "replay with --set failed"; }
cmp "$WORK/run/timeseries.csv" "$WORK/gains/timeseries.csv" ||
  fail "other controller gains changed the replayed estimates (recorded inputs not used)"

# The other observer on the same recording, and both side by side.
"$BIN/bpe-bag" replay "$DB" --observer centralized --out "$WORK/central" --quiet \
  >"$WORK/central.out" 2>&1 || { cat "$WORK/central.out"; fail "centralized replay failed"; }
cmp -s "$WORK/run/timeseries.csv" "$WORK/central/timeseries.csv" &&
  fail "the centralized replay gave the decentralized run's estimates"
"$BIN/bpe-bag" compare "$WORK/run" "$WORK/central" --out "$WORK/compare" >"$WORK/compare.out" 2>&1 ||
  { cat "$WORK/compare.out"; fail "compare failed"; }
grep -q "^run " "$WORK/compare.out" && grep -q "^central " "$WORK/compare.out" ||
  { cat "$WORK/compare.out"; fail "compare: a row is missing"; }
[ "$(wc -l <"$WORK/compare/compare.csv")" -eq 3 ] || fail "compare.csv: expected 2 rows"

# A setting the recording fixes is refused.
"$BIN/bpe-bag" replay "$DB" --set sensing.rate=50 --out "$WORK/bad" >"$WORK/bad.out" 2>&1 &&
  fail "replay accepted another rate"
grep -q "the recording fixes" "$WORK/bad.out" || { cat "$WORK/bad.out"; fail "no clear error for --set rate"; }

# A truncated recording: a clear error, exit 2, no crash.
cp "$DB" "$WORK/cut.db3"
truncate -s $(( $(stat -c %s "$DB") / 2 )) "$WORK/cut.db3"
"$BIN/bpe-bag" info "$WORK/cut.db3" >"$WORK/cut.out" 2>&1
rc=$?
[ "$rc" -eq 2 ] || { cat "$WORK/cut.out"; fail "bag info on a truncated file exited $rc, expected 2"; }
grep -q "corrupt or truncated" "$WORK/cut.out" || { cat "$WORK/cut.out"; fail "no clear error"; }
# bag play: a monitor started against the recording (another partition) sees the run's samples and
# writes the run's timeseries.csv, at the recorded pace and as fast as possible (a monitor that
# falls behind the played samples must still judge each against the truth that came with it).
for rate in 1 0; do
  PLAY_PART="${PARTITION}_play${rate}_$RANDOM"
  start_bg "monitor$rate" "$BIN/bpe-monitor" "$SCEN" --mode lockstep "${OPTS[@]}" --domain "$DOMAIN" \
    --partition "$PLAY_PART" --out "$WORK/played$rate" --quiet
  "$BIN/bpe-bag" play "$DB" --rate "$rate" --domain "$DOMAIN" --partition "$PLAY_PART" \
    >"$WORK/play$rate.out" 2>&1 || { cat "$WORK/play$rate.out"; fail "bag play --rate $rate failed"; }
  wait_bg "monitor$rate" 30
  cmp "$WORK/run/timeseries.csv" "$WORK/played$rate/timeseries.csv" || {
    cat "$WORK/monitor$rate.out"
    fail "the monitor of the recording played at --rate $rate wrote another timeseries.csv"
  }
done
echo "OK: recorded $(grep -c . "$WORK/run/timeseries.csv") rows, replay identical"
