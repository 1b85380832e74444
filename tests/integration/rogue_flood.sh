#!/usr/bin/env bash
# A flood of 1e5 forged statuses (distinct sender ids, one writer: `bpe-rogue --attacks flood`)
# written into agent 1's status partition, and 2e4 estimates and as many sensing samples under
# forged agent keys into every agent's partitions (a second rogue, `--attacks keys`; 1e5 of
# them on top of the status flood made the monitor fall behind on the 2 cores), while a
# lockstep run of the paper's closed loop goes (60 s at 100 Hz, a few seconds of wall time), from
# the world's tick 100 on (--flood-tick: the rogues read the clock; the logs of the run are
# written too late to tell). Every reader of those partitions (the world, the monitor, the
# agents) drops them in Cyclone's delivery, before making an instance for the key (the bus's key
# filter, the recorder's too). Beside it a third rogue writes 40 oversize
# estimates (1000-entry vectors, the unbounded type of rogue.idl under bpe.idl's type name:
# `--attacks oversize`) to every agent's estimate partition, about 2 s in: Cyclone drops them on
# receipt (deserialization against the bounded type fails).
# Shows: the run completes (every process exits 0, 6001 rows), the oversize estimates reached
# matched readers, the forged statuses are counted as unknown senders and the forged keys as
# indices out of range (network.json), the recorder counted what its filters dropped (run.db3's
# forged_keys); prints the resident memory of the world, agent 2 and the recorder before the
# flood and their peaks after (docs/qos.md, "Forged keys").
DOMAIN=${1:-85}
source "$(dirname "$0")/lib.sh"
SCEN="$SRC/scenarios/paper-closed-loop.yaml"
start_bg rogue "$BIN/bpe-rogue" --domain "$DOMAIN" --partition "$PARTITION" --agents 4 \
  --rate 100 --last-tick 6000 --duration 150 --mode lockstep --attacks flood \
  --flood-ids 100000 --flood-tick 100
start_bg keys "$BIN/bpe-rogue" --domain "$DOMAIN" --partition "$PARTITION" --agents 4 \
  --rate 100 --last-tick 6000 --duration 150 --mode lockstep --attacks keys \
  --flood-ids 20000 --flood-tick 100
start_bg oversize "$BIN/bpe-rogue" --domain "$DOMAIN" --partition "$PARTITION" --agents 4 \
  --mode lockstep --attacks oversize --flood-at 2
start_bg launch "$BIN/bpe-launch" "$SCEN" --mode lockstep --duration 60 --seed 3 \
  --domain "$DOMAIN" --partition "$PARTITION" --out "$WORK/out" --timeout 150

# VmRSS (or another field of /proc/PID/status, kB) of the run's process NAME, by the pid the
# launcher logs when it starts it.
rss() {
  local pid
  pid=$(sed -n "s/^ *started $1: pid \([0-9]*\)$/\1/p" "$WORK/out/logs/launcher.log" 2>/dev/null)
  [ -n "$pid" ] && awk -v f="${2:-VmRSS}:" '$1 == f {print $2}' "/proc/$pid/status" 2>/dev/null
}
# The VmRSS of the world and agent 2 before the flood (which starts at the world's tick 100,
# --flood-tick), their peaks after.
world0="" world1="" agent0="" agent1="" record0="" record1=""
while kill -0 "${BG_PID[launch]}" 2>/dev/null; do
  if grep -q "flood at" "$WORK/rogue.out"; then
    w=$(rss world VmHWM) a=$(rss agent-2 VmHWM) r=$(rss record VmHWM)
    [ -n "$w" ] && world1=$w
    [ -n "$a" ] && agent1=$a
    [ -n "$r" ] && record1=$r
  else
    w=$(rss world) a=$(rss agent-2) r=$(rss record)
    [ -n "$w" ] && world0=$w
    [ -n "$a" ] && agent0=$a
    [ -n "$r" ] && record0=$r
  fi
  sleep 0.1
done
wait_bg launch 170
[ "$BG_RC" -eq 0 ] || { tail -30 "$WORK/launch.out"; fail "bpe-launch exited $BG_RC"; }
rows=$(($(wc -l <"$WORK/out/timeseries.csv") - 1))
[ "$rows" -eq 6001 ] || fail "the recording has $rows rows, not 6001 (ticks 0..6000)"
wait_bg oversize 30
grep "oversize written" "$WORK/oversize.out" | grep -qv "(0 readers matched)" ||
  { cat "$WORK/oversize.out"; fail "no oversize estimate reached a reader"; }
grep -h "oversize written" "$WORK/oversize.out"
echo "world VmRSS ${world0:-?} kB before the flood, peak ${world1:-?} kB"
echo "agent 2 VmRSS ${agent0:-?} kB before the flood, peak ${agent1:-?} kB"
echo "recorder VmRSS ${record0:-?} kB before the flood, peak ${record1:-?} kB"
grep -h "finished after" "$WORK/out/logs/world.log"
grep -h "flood at\|flood done" "$WORK/rogue.out"
grep -h "keys done" "$WORK/keys.out"
require_rejects "$WORK/out/network.json" 1 "unknown sender" "agent or edge index out of range" ||
  fail "the forged statuses and keys were not counted as unknown senders and bad indices"
forged=$(python3 -c "import sqlite3, sys
c = sqlite3.connect(sys.argv[1])
r = c.execute(\"SELECT value FROM metadata WHERE key = 'forged_keys'\").fetchone()
print(r[0] if r else '')" "$WORK/out/run.db3") || fail "cannot read run.db3's metadata"
echo "the recorder dropped ${forged:-?} samples under forged keys"
[ -n "$forged" ] && [ "$forged" -gt 0 ] || fail "the recorder's key filters dropped nothing"
echo OK
