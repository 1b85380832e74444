#!/usr/bin/env bash
# The fault schedule in real time, applied by bpe-launch to the real processes: the paper's closed
# loop at 50 Hz for 12 s with agent 3 crashed at 3 s (SIGKILL of its process group) and restarted
# at 5 s (a new incarnation that joins the run under way), and agent 4 paused from 7 to 8 s
# (SIGSTOP, SIGCONT). Proves: the launcher's log has the four actions at their times (from the
# world's t = 0, never early, at most 0.25 s late), the scheduled kill is no failure (exit 0, the
# summary says "crashed by schedule at 3.00 s (restarted at 5.00 s)"), every other process and
# the restarted incarnation exit 0, the monitor saw agent 3 go and come back, and the run
# converges (final err_p below half the initial).
DOMAIN=${1:-38}
source "$(dirname "$0")/lib.sh"
SCEN="$WORK/faulty-closed-loop.yaml"
cp "$SRC/scenarios/paper-closed-loop.yaml" "$SCEN"
cat >>"$SCEN" <<'EOF'
faults:
  - {kind: crash, agent: 3, at: 3, restart: 5}
  - {kind: pause, agent: 4, from: 7, until: 8}
EOF
run_launch launch 60 "$SCEN" --mode realtime --rate 50 --duration 12 \
  --domain "$DOMAIN" --partition "$PARTITION" --out "$WORK/out"
tr '\r' '\n' <"$WORK/launch.out" | grep -v "^t " | tail -25
[ "$BG_RC" -eq 0 ] || fail "bpe-launch exited $BG_RC (a scheduled kill must not count as a failure)"
LOG="$WORK/out/logs/launcher.log"
[ -f "$LOG" ] || fail "no logs/launcher.log"

# Each action once, at its time: "bpe-launch: t = 3.004 s: crash agent-3 (...)".
python3 - "$LOG" <<'PY' || fail "the launcher log does not show the actions at their times"
import re, sys
log = open(sys.argv[1]).read()
want = [("crash", "agent-3", 3.0), ("restart", "agent-3", 5.0),
        ("pause", "agent-4", 7.0), ("resume", "agent-4", 8.0)]
ok = True
for verb, who, due in want:
    hits = re.findall(r"^bpe-launch: t = ([0-9.]+) s: %s %s .*due at ([0-9.]+) s\)(.*)$" % (verb, who),
                      log, re.M)
    if len(hits) != 1:
        print(f"{verb} {who}: {len(hits)} log lines, want 1"); ok = False; continue
    t, due_logged, rest = float(hits[0][0]), float(hits[0][1]), hits[0][2]
    print(f"{verb} {who}: at {t:.3f} s (due {due:.2f} s){rest}")
    if abs(due_logged - due) > 1e-9 or t < due or t > due + 0.25 or "not " in rest:
        ok = False
sys.exit(0 if ok else 1)
PY

OUT="$WORK/launch.out"
grep -q "bpe-launch: every process exited 0" "$OUT" || fail "the launcher did not report success"
grep -q "  agent-3: crashed by schedule at 3.00 s (restarted at 5.00 s); exit code 0" "$OUT" ||
  fail "the summary does not say agent 3 crashed by schedule and its restart exited 0"
grep -q "  agent-4: paused by schedule 7.00-8.00 s; exit code 0" "$OUT" ||
  fail "the summary does not say agent 4 was paused and exited 0"
for p in world monitor leader agent-2; do
  grep -q "  $p: exit code 0" "$OUT" || fail "$p did not exit 0"
done
grep -q "FAILED" "$OUT" && fail "a process is reported FAILED"
# The restarted incarnation joined the run under way (its log follows the first one's).
grep -q "restarted by schedule at t = " "$WORK/out/logs/agent-3.log" ||
  fail "agent-3.log has no restart marker"
after_restart=$(sed -n '/restarted by schedule/,$p' "$WORK/out/logs/agent-3.log")
grep -q "joined the run at tick" <<<"$after_restart" ||
  fail "the restarted agent 3 did not join the run under way"

python3 - "$WORK/out" <<'PY' || fail "the run did not converge, or the monitor missed the crash"
import json, sys
d = sys.argv[1]
s = json.load(open(d + "/summary.json"))
m = s["metrics"]["err_p"]
print(f"err_p {m['initial']:.3f} -> {m['final']:.3f}")
n = json.load(open(d + "/network.json"))
# Real time on a loaded machine: many overruns make the figures below meaningless; say so.
print(f"overruns (every process): {n['totals']['overruns']}")
ok = m["final"] < 0.5 * m["initial"]
ev = [(e["agent"], e["event"], round(e["t"], 2)) for e in n.get("process_events", [])]
print("monitor events:", ev)
# Agent 3 lost after its crash at 3 s and back after its restart at 5 s.
lost = [t for a, e, t in ev if a == 3 and e == "lost" and 3.0 <= t < 5.0]
back = [t for a, e, t in ev if a == 3 and e == "back" and t >= 5.0]
ok = ok and bool(lost) and bool(back)
sys.exit(0 if ok else 1)
PY
echo OK
