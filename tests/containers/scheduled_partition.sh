#!/usr/bin/env bash
# The scenario's fault schedule between containers, at the kernel (./bpe compose --faults --up):
# the paper's closed loop in real time at 100 Hz for 8 s, partitioned into {1, 2} and {3, 4} from
# 1.5 to 3 s. The processes run with --substrate netns (they do not emulate the partition);
# nftables in each vehicle container's network namespace drops the DDS packets from the other
# group in the window, on the world's clock. Proves, from the nftables counters that compose.py
# logs (read by the same nft call that changes the rules, and again after the window closed):
#  - nothing was dropped before the window; in it the cross-cut packets were dropped (at least
#    90% of those counted between the two readings); nothing after it; packets crossed the cut
#    again after it;
#  - network.json lists the partition as not emulated, and per link the samples stamped in the
#    window across the cut were not delivered (at most the few a repair brings after it), those
#    inside a group were;
#  - the run completes (every process exits 0, the verdict complete) and re-converges: final
#    err_p below half the initial and below 1.5x (+ 1e-3) the err_p of a clean run (bpe-sim, no
#    fault) at t = 8 - 3 s, the time the loop had to converge again since the window closed.
# Skips (exit 77) where containers cannot run, or without root, nft or nsenter.
DOMAIN=${1:-112}
source "$(dirname "$0")/lib.sh"
need_containers
[ "$(id -u)" -eq 0 ] || skip "needs root (nftables in the containers' network namespaces)"
command -v nft >/dev/null || skip "no nft"
command -v nsenter >/dev/null || skip "no nsenter"
SCEN="$WORK/partitioned-closed-loop.yaml"
cp "$SRC/scenarios/paper-closed-loop.yaml" "$SCEN"
cat >>"$SCEN" <<'EOF'
faults:
  - {kind: partition, from: 1.5, until: 3, groups: [[1, 2], [3, 4]]}
EOF
OPTS=(--rate 100 --duration 8)
sim_reference clean "$SRC/scenarios/paper-closed-loop.yaml" "${OPTS[@]}"
compose_up partition 90 "$SCEN" --out "$WORK/rt" --mode realtime --domain "$DOMAIN" "${OPTS[@]}" \
  --faults
show_run partition
[ "$BG_RC" -eq 0 ] || fail "./bpe compose --faults --up exited $BG_RC"
grep -q -- '"--substrate", "netns"' "$WORK/rt/docker-compose.yml" ||
  fail "the processes were not told that the kernel applies the partition"

PYTHONDONTWRITEBYTECODE=1 PYTHONPATH="$SRC/tests/integration" python3 - "$WORK/partition.out" "$WORK/rt" "$WORK/clean/timeseries.csv" <<'PY' || fail "the partition was not the kernel's, not only in its window, or the loop did not converge again"
import csv, json, re, sys
from partition_links import Checks, check_counters, check_links, window_links
log = open(sys.argv[1]).read()
d = sys.argv[2]
check = Checks()
counters = r"nftables counters of fault 1: (\d+) DDS packets between its vehicles, (\d+) dropped"
on = re.findall(r"t = ([0-9.]+) s: network fault on .*: (\d+) directed vehicle pair\(s\); "
                + counters + "$", log, re.M)
off = re.findall(r"t = ([0-9.]+) s: network fault off .*: (\d+) directed vehicle pair\(s\); "
                 + counters + r" \(just after: (\d+) packets, (\d+) dropped\)$", log, re.M)
end = re.findall(r"at the end: " + counters, log, re.M)
check(len(on) == 1 and len(off) == 1 and len(end) == 1, "one on, one off and one end line")
if not check.ok:
    sys.exit(1)
t_on, pairs, cross_on, drop_on = float(on[0][0]), int(on[0][1]), int(on[0][2]), int(on[0][3])
t_off, cross_off, drop_off = float(off[0][0]), int(off[0][2]), int(off[0][3])
cross_after, drop_after = int(off[0][4]), int(off[0][5])
cross_end, drop_end = int(end[0][0]), int(end[0][1])
print(f"on at {t_on:.3f} s, off at {t_off:.3f} s; cross-cut packets {cross_on} / {cross_off} "
      f"({cross_after} after) / {cross_end}, dropped {drop_on} / {drop_off} ({drop_after} after) /"
      f" {drop_end}")
check(1.5 <= t_on < 3.0 <= t_off, "rules in from 1.5 s, out from 3 s (the world's clock)")
check_counters(check, pairs, cross_on, drop_on, cross_off, drop_off, cross_after, drop_after,
               cross_end, drop_end)

s = json.load(open(d + "/summary.json"))
n = json.load(open(d + "/network.json"))
check([f["emulated"] for f in n["faults"]] == [False], "network.json: the partition is not emulated")
group = {1: 0, 2: 0, 3: 1, 4: 1}
cut, inside = window_links(n, group)
# 150 samples a link in the window; a repair after it may bring the last of a writer's history
# (depth 8) and the ticks at the window's edges.
check_links(check, cut, inside, min_sent=100, max_cut_share=0.15)
m = s["metrics"]["err_p"]
clean = {round(float(r["t"]), 6): float(r["err_p"]) for r in csv.DictReader(open(sys.argv[3]))}
bound = 1.5 * clean[5.0] + 1e-3
print(f"err_p {m['initial']:.3f} -> {m['final']:.3f} (max {m['max']:.3f}); clean run: "
      f"{clean[5.0]:.3f} at 5 s, {clean[8.0]:.3f} at 8 s; overruns {n['totals']['overruns']}")
check(m["final"] < 0.5 * m["initial"] and m["final"] < bound,
      f"converges again after the window (final err_p below {bound:.3f})")
sys.exit(0 if check.ok else 1)
PY
echo OK
