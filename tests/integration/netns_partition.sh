#!/usr/bin/env bash
# The netns substrate (bpe-launch --substrate netns): every process in its own network namespace
# on a bridge, unicast discovery, and the schedule's partition applied by nftables in the switch
# instead of the processes. The paper's closed loop at 100 Hz for 12 s, partitioned into {1, 2}
# and {3, 4} from 3 to 6 s (err_p peaks at about 18 when the cut heals and is back near 0.1 at
# 12 s in ./bpe sim; at 50 Hz the same cut diverges, in the simulator too). Proves:
#  - the partition is the switch's: summary.json/network.json list it as not emulated, the
#    switch dropped no packet before the window, dropped packets in it, none after it, and
#    packets crossed the cut again after it;
#  - per link (network.json windows), the samples stamped in the window across the cut were not
#    delivered (at most the few a repair brings after the window), those inside a group were;
#  - the run converges after it (final err_p below half the initial), every process exits 0;
#  - the namespaces are removed: at the end of a run, on Ctrl-C (exit 130, every process gone),
#    and the leftovers of a launcher killed with SIGKILL by the next launcher.
# Skips (exit 77) without root, `ip netns` or nft.
DOMAIN=${1:-39}
source "$(dirname "$0")/lib.sh"
# skip WHY: exit 77 (SKIP_RETURN_CODE in CMake), nothing kept.
skip() { echo "SKIP: $*"; rm -rf "$WORK"; trap - EXIT; exit 77; }
[ "$(id -u)" -eq 0 ] || skip "needs root (network namespaces)"
command -v ip >/dev/null && command -v nft >/dev/null || skip "ip or nft not installed"
probe="bpeprobe$$"
ip netns add "$probe" 2>/dev/null || skip "cannot create network namespaces"
ip netns exec "$probe" nft add table bridge t 2>/dev/null ||
  { ip netns del "$probe"; skip "nftables bridge tables not available"; }
ip netns del "$probe"

SCEN="$WORK/partitioned-closed-loop.yaml"
cp "$SRC/scenarios/paper-closed-loop.yaml" "$SCEN"
cat >>"$SCEN" <<'EOF'
faults:
  - {kind: partition, from: 3, until: 6, groups: [[1, 2], [3, 4]]}
EOF
RUN=("$SCEN" --mode realtime --rate 100 --substrate netns --domain "$DOMAIN")

# namespaces_of PID: the namespaces of the launcher with that pid.
namespaces_of() { ip netns list | grep -o "^bpenet$1-[a-z0-9]*" || true; }
# launcher_pid OUT: the pid in "namespaces bpenet<pid>-*" of a launcher's output.
launcher_pid() { sed -n 's/^  namespaces bpenet\([0-9]*\)-\*.*/\1/p' "$1" | head -1; }
# child_pids OUT: the pids of "  started NAME: pid N".
child_pids() { sed -n 's/^  started [a-z0-9-]*: pid \([0-9]*\)$/\1/p' "$1"; }
# wait_started OUT N: waits (bounded) until N processes are reported started.
wait_started() {
  for _ in $(seq 1 300); do
    [ "$(child_pids "$1" | wc -l)" -ge "$2" ] && return 0
    sleep 0.1
  done
  cat "$1"; fail "the launcher did not start its $2 processes"
}
KILLED_PIDS=()
netns_exit() {
  local rc=$? p
  for p in "${KILLED_PIDS[@]}"; do kill -KILL -- "-$p" 2>/dev/null; done
  ( (exit "$rc"); cleanup )
  exit "$rc"
}
trap netns_exit EXIT

# ---- A launcher killed with SIGKILL leaves its namespaces and its processes: the next launcher
# kills the processes still in them and removes them.
start_bg dead "$BIN/bpe-launch" "${RUN[@]}" --duration 30 --partition "${PARTITION}_dead" \
  --out "$WORK/dead" --timeout 60
wait_started "$WORK/dead.out" 6
dead=$(launcher_pid "$WORK/dead.out")
[ -n "$dead" ] || { cat "$WORK/dead.out"; fail "no namespaces line in the launcher's output"; }
KILLED_PIDS=($(child_pids "$WORK/dead.out"))  # stopped at the exit of this script in any case
kill -KILL "$dead"
wait_bg dead 10
[ "$(namespaces_of "$dead" | wc -l)" -eq 6 ] ||
  fail "the killed launcher should have left 6 namespaces: $(namespaces_of "$dead")"
for p in "${KILLED_PIDS[@]}"; do kill -0 "$p" 2>/dev/null || fail "process $p of the killed launcher ended by itself"; done

# ---- The partitioned run.
run_launch launch 60 "${RUN[@]}" --duration 12 --partition "$PARTITION" --out "$WORK/out"
tr '\r' '\n' <"$WORK/launch.out" | grep -v "^t " | tail -25
[ "$BG_RC" -eq 0 ] || fail "bpe-launch exited $BG_RC"
grep -q "removed namespace bpenet$dead-sw of an earlier run" "$WORK/launch.out" ||
  fail "the leftovers of the killed launcher were not removed"
[ -z "$(namespaces_of "$dead")" ] || fail "leftover namespaces remain: $(namespaces_of "$dead")"
for p in "${KILLED_PIDS[@]}"; do
  kill -0 "$p" 2>/dev/null && fail "process $p of the killed launcher still runs"
done
me=$(launcher_pid "$WORK/launch.out")
[ -z "$(namespaces_of "$me")" ] || fail "the run left its namespaces: $(namespaces_of "$me")"
for p in world monitor leader agent-2 agent-3 agent-4; do
  grep -q "  $p: exit code 0" "$WORK/launch.out" || fail "$p did not exit 0"
done

PYTHONDONTWRITEBYTECODE=1 PYTHONPATH="$SRC/tests/integration" python3 - "$WORK/out/logs/launcher.log" "$WORK/out" <<'PY' || fail "the partition was not the switch's, or not only in its window"
import json, re, sys
from partition_links import Checks, check_counters, check_links, window_links
log = open(sys.argv[1]).read()
d = sys.argv[2]
check = Checks()
# "bpe-launch: t = 3.001 s: network fault on (fault 1, ...): 8 directed vehicle pair(s);
#  switch counters of fault 1: C DDS packets between its vehicles, D dropped"
line = r"^bpe-launch: t = ([0-9.]+) s: network fault %s .*: (\d+) directed vehicle pair\(s\); " \
       r"switch counters of fault 1: (\d+) DDS packets between its vehicles, (\d+) dropped$"
on, off = re.findall(line % "on", log, re.M), re.findall(line % "off", log, re.M)
end = re.findall(r"^bpe-launch: at the end: switch counters of fault 1: (\d+) DDS packets "
                 r"between its vehicles, (\d+) dropped$", log, re.M)
check(len(on) == 1 and len(off) == 1 and len(end) == 1, "one on, one off and one end line")
if not check.ok:
    sys.exit(1)
t_on, pairs, cross_on, drop_on = float(on[0][0]), int(on[0][1]), int(on[0][2]), int(on[0][3])
t_off, cross_off, drop_off = float(off[0][0]), int(off[0][2]), int(off[0][3])
cross_end, drop_end = int(end[0][0]), int(end[0][1])
print(f"on at {t_on:.3f} s, off at {t_off:.3f} s; cross-cut packets {cross_on} / {cross_off} /"
      f" {cross_end}, dropped {drop_on} / {drop_off} / {drop_end}")
check(3.0 <= t_on <= 3.25 and 6.0 <= t_off <= 6.25, "rules in at 3 s and out at 6 s")
# (The switch's counters are read once when the rules come out: that reading is "after" too.)
check_counters(check, pairs, cross_on, drop_on, cross_off, drop_off, cross_off, drop_off,
               cross_end, drop_end)

s = json.load(open(d + "/summary.json"))
n = json.load(open(d + "/network.json"))
check([f["emulated"] for f in n["faults"]] == [False], "network.json: the partition is not emulated")
check([f["emulated"] for f in s.get("faults", [])] in ([False], []), "summary.json agrees")
group = {1: 0, 2: 0, 3: 1, 4: 1}
cut, inside = window_links(n, group)
# A repair after the window may bring the last samples of a writer's history (depth 8) and the
# ticks at the window's edge (11 of 300 seen): at most 5%.
check_links(check, cut, inside, min_sent=250, max_cut_share=0.05)
m = s["metrics"]["err_p"]
print(f"err_p {m['initial']:.3f} -> {m['final']:.3f}")
# Real time on a loaded machine: many overruns make these figures meaningless; say so.
print(f"overruns (every process): {n['totals']['overruns']}")
check(m["final"] < 0.5 * m["initial"], "converges after the partition")
sys.exit(0 if check.ok else 1)
PY

# ---- Ctrl-C: every process stopped, the namespaces removed, exit 130.
start_bg int "$BIN/bpe-launch" "${RUN[@]}" --duration 30 --partition "${PARTITION}_int" \
  --out "$WORK/int" --timeout 60
wait_started "$WORK/int.out" 6
int=$(launcher_pid "$WORK/int.out")
pids=$(child_pids "$WORK/int.out")
sleep 2
kill -INT "$int"
wait_bg int 30
[ "$BG_RC" -eq 130 ] || { cat "$WORK/int.out"; fail "Ctrl-C: bpe-launch exited $BG_RC, not 130"; }
[ -z "$(namespaces_of "$int")" ] || fail "Ctrl-C left namespaces: $(namespaces_of "$int")"
for p in $pids; do kill -0 "$p" 2>/dev/null && fail "Ctrl-C left process $p running"; done
echo OK
