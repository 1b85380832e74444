#!/usr/bin/env bash
# A world that goes silent under way and never sends its finish clock: stopped (SIGSTOP) during
# a lockstep run, it still exists but sends nothing more, and its liveliness lease expires.
# Shows: every vehicle ends by itself, --dead-timeout after it lost the world, with exit code 1
# and "the world was lost at tick K of N; stopped after --dead-timeout (1 s)" in its log; the
# monitor ends its recording 3 s after the loss with exit code 1, naming the lost world and the
# recording that stops short (docs/architecture.md, "Process skeleton"). Then the test ends the
# stopped world itself (SIGKILL), and bpe-launch exits 1.
DOMAIN=${1:-100}
source "$(dirname "$0")/lib.sh"
SCEN="$SRC/scenarios/paper-closed-loop.yaml"
start_bg launch "$BIN/bpe-launch" "$SCEN" --mode lockstep --duration 200 --dead-timeout 1 \
  --domain "$DOMAIN" --partition "$PARTITION" --out "$WORK/out" --timeout 90
world=$(under_way "$WORK/launch.out" world "$WORK/out")
[ -n "$world" ] || { cat "$WORK/launch.out"; fail "the world did not start"; }
sleep 1
kill -STOP "$world" || fail "cannot stop the world (pid $world)"
# Every vehicle and the monitor end by themselves (bpe-launch logs each exit as it comes); at
# most 60 s (the lease is 1.5 s, --dead-timeout 1 s, the monitor's drain 3 s).
names=(leader agent-2 agent-3 agent-4 monitor)
for _ in $(seq 1 600); do
  left=0
  for p in "${names[@]}"; do grep -q "^bpe-launch: $p (pid [0-9]*) " "$WORK/launch.out" || left=1; done
  [ "$left" -eq 0 ] && break
  sleep 0.1
done
kill -KILL "$world"
wait_bg launch 60
tail -12 "$WORK/launch.out"
for p in "${names[@]}"; do
  grep -q "^bpe-launch: $p (pid [0-9]*) FAILED: exit code 1 " "$WORK/launch.out" ||
    fail "$p did not end by itself with exit code 1 after the world went silent"
done
for p in leader agent-2 agent-3 agent-4; do
  grep -q "the world was lost at tick [0-9]* of 20001; stopped after --dead-timeout (1 s)" \
    "$WORK/out/logs/$p.log" || fail "$p does not say that it lost the world"
done
grep -q "run incomplete: the recording stops at t = [0-9.]* s of 200.000 s.*world was lost" \
  "$WORK/out/logs/monitor.log" || fail "the monitor does not name the stopped recording and the lost world"
[ "$BG_RC" -eq 1 ] || fail "bpe-launch exited $BG_RC, not 1"
echo OK
