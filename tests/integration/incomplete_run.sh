#!/usr/bin/env bash
# Honest exit codes: a run that is incomplete ends with a non-zero exit status of bpe-launch and
# of the monitor, each naming the reason.
# 1. The world is killed (SIGKILL) under way: the recording stops short of the duration and the
#    world is lost; the monitor exits 1 saying so, the launcher exits 1 with both reasons.
# 2. An agent exits with an error (SIGTERM: exit 130): the world declares it dead (exit 1), the
#    monitor sees its failure (exit 1), the launcher names the agent's exit code.
# The loss of a process that a scheduled fault takes down is not a failure
# (distributed.realtime_fault_schedule); one that no fault explains is (killed_agent.sh).
DOMAIN=${1:-46}
source "$(dirname "$0")/lib.sh"
SCEN="$SRC/scenarios/paper-closed-loop.yaml"

# ---- 1. The world killed under way.
start_bg launch1 "$BIN/bpe-launch" "$SCEN" --mode lockstep --duration 200 --dead-timeout 1 \
  --domain "$DOMAIN" --partition "${PARTITION}_1" --out "$WORK/out1" --timeout 90
pid=$(under_way "$WORK/launch1.out" world "$WORK/out1")
[ -n "$pid" ] || { cat "$WORK/launch1.out"; fail "1: the world did not start"; }
sleep 1
kill -KILL "$pid" || fail "1: cannot kill the world (pid $pid)"
wait_bg launch1 110
tail -12 "$WORK/launch1.out"
[ "$BG_RC" -eq 1 ] || fail "1: bpe-launch exited $BG_RC, not 1"
grep -q "  monitor: exit code 1" "$WORK/launch1.out" || fail "1: the monitor did not exit 1"
grep -q "run incomplete: the recording stops at t = [0-9.]* s of 200.000 s" \
  "$WORK/out1/logs/monitor.log" || fail "1: the monitor does not say that the recording stopped short"
grep -q "world was lost" "$WORK/out1/logs/monitor.log" || fail "1: the monitor does not name the lost world"
grep -q "FAILED, run incomplete: the recording stops at .*world was lost.*world: killed by signal 9" \
  "$WORK/launch1.out" || fail "1: the launcher's final line does not give the reasons"
grep -q "rejected samples 0" "$WORK/launch1.out" || fail "1: the final line does not list the rejects"

# ---- 2. An agent exits with an error.
start_bg launch2 "$BIN/bpe-launch" "$SCEN" --mode lockstep --duration 200 --dead-timeout 1 \
  --domain "$DOMAIN" --partition "${PARTITION}_2" --out "$WORK/out2" --timeout 90
pid=$(under_way "$WORK/launch2.out" agent-3 "$WORK/out2")
[ -n "$pid" ] || { cat "$WORK/launch2.out"; fail "2: agent 3 did not start"; }
sleep 1
kill -TERM "$pid" || fail "2: cannot stop agent 3 (pid $pid)"
wait_bg launch2 110
tail -12 "$WORK/launch2.out"
[ "$BG_RC" -eq 1 ] || fail "2: bpe-launch exited $BG_RC, not 1"
grep -q "agent 3 declared dead" "$WORK/out2/logs/world.log" || fail "2: the world did not declare agent 3 dead"
grep -q "run incomplete: declared dead without a scheduled fault: agent 3" \
  "$WORK/out2/logs/world.log" || fail "2: the world does not name agent 3 as the reason"
grep -q "  world: exit code 1" "$WORK/launch2.out" || fail "2: the world did not exit 1"
grep -q "run incomplete: .*agent 3 reported a failure" "$WORK/out2/logs/monitor.log" ||
  fail "2: the monitor does not name agent 3's failure"
grep -q "FAILED, run incomplete: .*agent-3: exit code 130" "$WORK/launch2.out" ||
  fail "2: the launcher's final line does not name agent 3's exit code"
echo OK
