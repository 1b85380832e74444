#!/usr/bin/env bash
# A recorder killed with SIGKILL in the middle of a run leaves a valid database with every batch
# it committed: bpe-record started by hand beside a run (bpe-launch --no-record, real time), killed
# once it has stored samples; the run goes on, and `bag info` and the sqlite3 shell read what it
# stored, marked incomplete.
DOMAIN=${1:-66}
source "$(dirname "$0")/lib.sh"
SCEN="$SRC/scenarios/paper-closed-loop.yaml"
PART="${PARTITION}_$RANDOM"
OPTS=(--mode realtime --duration 6 --seed 3 --domain "$DOMAIN" --partition "$PART")
start_bg record "$BIN/bpe-record" "$SCEN" "${OPTS[@]}" --out "$WORK/rec"
start_bg launch "$BIN/bpe-launch" "$SCEN" "${OPTS[@]}" --no-record --out "$WORK/run" --quiet \
  --timeout 60
DB="$WORK/rec/run.db3"
count() {
  python3 - "$DB" <<'PY' 2>/dev/null || echo 0
import sqlite3, sys
print(sqlite3.connect("file:" + sys.argv[1] + "?mode=ro", uri=True).execute(
    "SELECT COUNT(*) FROM samples").fetchone()[0])
PY
}
n=0
for _ in $(seq 1 300); do
  n=$(count)
  [ "$n" -gt 2000 ] && break
  sleep 0.1
done
[ "$n" -gt 2000 ] || { cat "$WORK/record.out"; fail "the recorder stored only $n samples"; }
kill -KILL "${BG_PID[record]}"
wait "${BG_PID[record]}" 2>/dev/null
unset "BG_PID[record]"
[ -e "$DB-wal" ] || echo "note: no -wal file left (everything checkpointed)"
wait_bg launch 80
# The run's own verdict is not this test's (a real-time run on a loaded machine may miss a row);
# the recorder publishes nothing, so its death cannot change it.
echo "the run exited $BG_RC"
"$BIN/bpe-bag" info "$DB" >"$WORK/info.out" 2>&1 || { cat "$WORK/info.out"; fail "bag info refused the killed recorder's database"; }
grep -q "INCOMPLETE" "$WORK/info.out" || { cat "$WORK/info.out"; fail "not marked incomplete"; }
if command -v sqlite3 >/dev/null; then
  [ "$(sqlite3 "$DB" "PRAGMA integrity_check")" = ok ] || fail "integrity_check failed"
  stored=$(sqlite3 "$DB" "SELECT COUNT(*) FROM samples")
  [ "$stored" -ge "$n" ] || fail "$stored samples after the kill, $n seen committed before it"
  sqlite3 "$DB" "SELECT value FROM metadata WHERE key = 'fingerprint'" | grep -Eq '^[0-9a-f]{16}$' ||
    fail "no fingerprint in the metadata"
fi
echo "OK: the killed recorder's database holds $(grep -o '[0-9]* stored' "$WORK/info.out")"
