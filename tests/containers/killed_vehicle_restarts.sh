#!/usr/bin/env bash
# A vehicle container whose process is killed (SIGKILL from the host, as a crash) 3 s into a real-
# time run comes back by its restart policy (on-failure): a new incarnation that joins the run
# under way. The monitor reports the loss and the return (network.json's process events), every
# other vehicle exits 0 and is not restarted, the restarted agent 3 exits 0 and converges again
# (final err_p_3 below half its initial value: it starts again from its initial estimate). Whether
# the world also declares agent 3 dead depends on when the new incarnation's status reaches it
# (it is down about 2 s here, the liveliness lease is 1.5 s): if it does, the run is incomplete
# (world and monitor exit 1, as for any unscheduled loss with ./bpe run) and the only reason given
# is agent 3's loss; if not, every process exits 0.
DOMAIN=${1:-62}
source "$(dirname "$0")/lib.sh"
need_containers
SCEN="$SRC/scenarios/paper-closed-loop.yaml"
compose_up killed 90 "$SCEN" --out "$WORK/rt" --mode realtime --rate 100 --duration 18 \
  --domain "$DOMAIN" --kill agent-3@3
show_run killed
[ "$BG_RC" -le 1 ] || fail "./bpe compose --up exited $BG_RC"
export RC=$BG_RC
grep -q "t = 3.[0-9]* s: agent-3: SIGKILL" "$WORK/killed.out" || fail "agent-3 was not killed at 3 s"
python3 - "$WORK/rt" <<'PY' || fail "exit codes, restarts or the monitor's report wrong"
import json, re, sys
d = sys.argv[1]
c = json.load(open(d + "/containers.json"))
for svc, st in c.items():
    print(f"{svc}: exit {st['code']}, restarts {st['restarts']}")
ok = c["agent-3"]["restarts"] == 1 and c["agent-3"]["code"] == 0
ok = ok and all(c[s]["code"] == 0 and c[s]["restarts"] == 0 for s in ("leader", "agent-2", "agent-4"))
n = json.load(open(d + "/network.json"))
ev = [(e["agent"], e["event"], round(e["t"], 2)) for e in n.get("process_events", [])]
print("lost:", n["lost"], "monitor events:", ev, "verdict:", n["verdict"]["incomplete"])
lost = [t for a, e, t in ev if a == 3 and e == "lost" and t >= 3.0]
ok = ok and bool(lost) and any(a == 3 and e == "back" and t > lost[0] for a, e, t in ev)
import os
if os.environ["RC"] == "1":
    ok = ok and c["world"]["code"] == 1 and c["monitor"]["code"] == 1
    ok = ok and all("agent 3" in r or "world reported a failure" in r or "recording stops" in r
                    or "recording misses" in r
                    for r in n["verdict"]["incomplete"])
else:
    ok = ok and c["world"]["code"] == 0 and c["monitor"]["code"] == 0 and n["verdict"]["complete"]
log = open(d + "/logs/agent-3.log").read()
joins = [int(k) for k in re.findall(r"joined the run at tick (\d+)", log)]
print("agent 3 joined at ticks", joins)
ok = ok and any(k > 300 for k in joins) and "done at tick 1801 of 1801" in log
sys.exit(0 if ok else 1)
PY
first3=$(first_metric "$WORK/rt/timeseries.csv" err_p_3)
last3=$(final_metric "$WORK/rt/timeseries.csv" err_p_3)
echo "restarted agent 3: err_p_3 $first3 at t = 0, $last3 at the end"
less_than "$last3" "$(python3 -c "print(0.5 * float('$first3'))")" ||
  fail "restarted agent 3 did not converge again (err_p_3 $last3)"
echo OK
