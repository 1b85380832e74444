#!/usr/bin/env bash
# An agent killed with SIGKILL in the middle of a run is reported by the launcher (exit status)
# and by the monitor (liveliness lost); the other vehicles keep running and exit 0, the world and
# the monitor exit 1 (the run is incomplete: an agent was lost, no fault scheduled it). First in
# real time, where the agent is then restarted by hand (a new incarnation): it joins the run under
# way, the others accept its samples, and its estimate converges again; then in lockstep (the
# world declares the agent dead and stops waiting for it, its neighbours predict it).
DOMAIN=${1:-36}
source "$(dirname "$0")/lib.sh"
SCEN="$SRC/scenarios/paper-closed-loop.yaml"
start_bg launch "$BIN/bpe-launch" "$SCEN" --mode realtime --rate 100 --duration 8 \
  --domain "$DOMAIN" --partition "$PARTITION" --out "$WORK/out" --timeout 60
# Wait (bounded) for agent 3 to start and for the run to be under way (the monitor's live line,
# once a second, shows t >= 1 s).
pid=""
for _ in $(seq 1 300); do
  pid=$(sed -n 's/^  started agent-3: pid \([0-9]*\)$/\1/p' "$WORK/launch.out")
  [ -n "$pid" ] && grep -qE "^t +[1-9]" "$WORK/launch.out" && break
  sleep 0.1
done
[ -n "$pid" ] || { cat "$WORK/launch.out"; fail "agent 3 did not start"; }
kill -KILL "$pid" || fail "cannot kill agent 3 (pid $pid)"
# Once the monitor has noticed the loss (liveliness lease 1.5 s; bounded wait), restart it by
# hand, as an operator would, with the run's arguments.
for _ in $(seq 1 100); do
  grep -q "agent 3 lost" "$WORK/out/logs/monitor.log" "$WORK/launch.out" 2>/dev/null && break
  sleep 0.1
done
start_bg agent3b "$BIN/bpe-agent" "$SCEN" --id 3 --mode realtime --rate 100 --duration 8 \
  --domain "$DOMAIN" --partition "$PARTITION"
wait_bg agent3b 60
[ "$BG_RC" -eq 0 ] || { cat "$WORK/agent3b.out"; fail "restarted agent 3 exited $BG_RC"; }
grep -q "joined the run at tick" "$WORK/agent3b.out" || fail "restarted agent 3 did not join late"
wait_bg launch 80
cat "$WORK/launch.out" | tr '\r' '\n' | grep -v "^t " | tail -20
[ "$BG_RC" -ne 0 ] || fail "bpe-launch did not report the failure (exit 0)"
grep -q "agent-3 (pid $pid) FAILED: killed by signal 9" "$WORK/launch.out" ||
  fail "launcher did not report agent 3 killed"
grep -q "agent 3 lost" "$WORK/out/logs/monitor.log" "$WORK/launch.out" ||
  fail "monitor did not report agent 3 lost"
for p in leader agent-2 agent-4; do
  grep -q "  $p: exit code 0" "$WORK/launch.out" || fail "$p did not exit 0"
done
for p in world monitor; do
  grep -q "  $p: exit code 1" "$WORK/launch.out" || fail "$p did not exit 1 (incomplete run)"
done
grep -q "run incomplete: .*agent 3 was lost" "$WORK/out/logs/monitor.log" ||
  fail "the monitor does not name agent 3's loss as the reason"
python3 - "$WORK/out/network.json" <<'PY' || fail "network.json does not list agent 3 as lost"
import json, sys
j = json.load(open(sys.argv[1]))
print("lost:", j["lost"])
sys.exit(0 if 3 in j["lost"] else 1)
PY
# The restarted agent started again from its initial estimate (err_p_3 2.24 at t = 0) and
# converged again: on loopback it is back under 0.1 within 5 s; the bound is half the initial.
first3=$(first_metric "$WORK/out/timeseries.csv" err_p_3)
last3=$(final_metric "$WORK/out/timeseries.csv" err_p_3)
echo "restarted agent 3: err_p_3 $first3 at t = 0, $last3 at the end"
less_than "$last3" "$(python3 -c "print(0.5 * float('$first3'))")" ||
  fail "restarted agent 3 did not converge again (err_p_3 $last3)"

# ---- Lockstep: a long run (many ticks), agent 3 killed once it is under way.
start_bg launch2 "$BIN/bpe-launch" "$SCEN" --mode lockstep --duration 200 \
  --domain "$DOMAIN" --partition "${PARTITION}_ls" --out "$WORK/out2" --timeout 90
pid=""
for _ in $(seq 1 200); do
  pid=$(sed -n 's/^  started agent-3: pid \([0-9]*\)$/\1/p' "$WORK/launch2.out")
  [ -n "$pid" ] && grep -q "starting" "$WORK/out2/logs/world.log" 2>/dev/null && break
  sleep 0.1
done
[ -n "$pid" ] || { cat "$WORK/launch2.out"; fail "lockstep: agent 3 did not start"; }
sleep 1
kill -KILL "$pid" || fail "lockstep: cannot kill agent 3 (pid $pid)"
wait_bg launch2 110
grep -q "agent 3 declared dead" "$WORK/out2/logs/world.log" || fail "lockstep: world did not declare agent 3 dead"
grep -q "finished after" "$WORK/out2/logs/world.log" || fail "lockstep: the world did not finish"
grep -q "agent-3 (pid $pid) FAILED: killed by signal 9" "$WORK/launch2.out" ||
  fail "lockstep: launcher did not report agent 3 killed"
for p in leader agent-2 agent-4; do
  grep -q "  $p: exit code 0" "$WORK/launch2.out" || fail "lockstep: $p did not exit 0"
done
for p in world monitor; do
  grep -q "  $p: exit code 1" "$WORK/launch2.out" || fail "lockstep: $p did not exit 1"
done
grep -h "declared dead\|finished after" "$WORK/out2/logs/world.log"
echo OK
