#!/usr/bin/env bash
# Run fingerprint: a process started with another seed (so another run) is refused by the others.
# 1. A stray agent 2 (--seed 999) beside a whole lockstep run (2001 ticks): it refuses the
#    world's fingerprint and exits 3, naming both fingerprints; the world and the monitor refuse
#    it, naming both; the run completes (exit 0) and the launcher lists the refused process in
#    its final line.
# 2. A run whose only agent 2 is such a stray: the world does not start, and says which process
#    is missing and why (its fingerprint and the run's).
DOMAIN=${1:-45}
source "$(dirname "$0")/lib.sh"
SCEN="$SRC/scenarios/paper-closed-loop.yaml"

# 2001 ticks, so that the world is still running when it matches the stray's status writer
# (with 201 ticks it was once done, beside other DDS tests, before it had heard the stray).
start_bg stray "$BIN/bpe-agent" "$SCEN" --id 2 --mode lockstep --duration 20 --seed 999 \
  --domain "$DOMAIN" --partition "$PARTITION" --start-timeout 60
run_launch launch 90 "$SCEN" --mode lockstep --duration 20 --domain "$DOMAIN" \
  --partition "$PARTITION" --out "$WORK/out" --quiet
[ "$BG_RC" -eq 0 ] || { cat "$WORK/launch.out"; fail "bpe-launch exited $BG_RC"; }
fp=$(sed -n 's/.*run fingerprint \([0-9a-f]\{16\}\).*/\1/p' "$WORK/out/logs/launcher.log" | head -1)
[ -n "$fp" ] || fail "the launcher does not state the run fingerprint"
wait_bg stray 30
[ "$BG_RC" -eq 3 ] || { cat "$WORK/stray.out"; fail "the stray agent exited $BG_RC, not 3"; }
grep -q "refused world .*is not this run's" "$WORK/stray.out" ||
  { cat "$WORK/stray.out"; fail "the stray agent did not refuse the world's fingerprint"; }
grep "refused world" "$WORK/stray.out" | grep -q "fingerprint $fp " ||
  fail "the stray's refusal does not name the run's fingerprint $fp"
# The fingerprint is judged at the bus boundary, before the incarnation rule: the world and the
# monitor refuse the stray by name, whichever of the two agents 2 they heard first.
for proc in world monitor; do
  grep -q "refused agent 2 .*this run's $fp" "$WORK/out/logs/$proc.log" ||
    { cat "$WORK/out/logs/$proc.log"; fail "the $proc did not refuse the stray agent 2 by name"; }
done
grep -q "run complete; .*refused processes of another run fingerprint: agent 2" "$WORK/launch.out" ||
  { cat "$WORK/launch.out"; fail "the launcher does not report the refused process"; }
python3 - "$WORK/out/network.json" <<'PY' || fail "network.json does not list the refused agent 2"
import json, sys
v = json.load(open(sys.argv[1]))["verdict"]
print("verdict:", v)
sys.exit(0 if v["complete"] and any(r["id"] == 2 for r in v["refused"]) else 1)
PY
grep -h "refused" "$WORK/stray.out" "$WORK/out/logs/world.log" | head -2

# ---- 2. The only agent 2 is a stray: the world refuses to start the run.
P2="${PARTITION}_2"
common=(--mode lockstep --duration 20 --domain "$DOMAIN" --partition "$P2")
start_bg world2 "$BIN/bpe-world" "$SCEN" "${common[@]}" --start-timeout 8
start_bg monitor2 "$BIN/bpe-monitor" "$SCEN" "${common[@]}" --out "$WORK/out2" --quiet
start_bg leader2 "$BIN/bpe-leader" "$SCEN" "${common[@]}" --id 1
start_bg stray2 "$BIN/bpe-agent" "$SCEN" "${common[@]}" --id 2 --seed 999
for i in 3 4; do start_bg "agent2_$i" "$BIN/bpe-agent" "$SCEN" "${common[@]}" --id "$i"; done
wait_bg world2 40
[ "$BG_RC" -eq 2 ] || { cat "$WORK/world2.out"; fail "the world exited $BG_RC, not 2"; }
grep -q "missing: agent 2 (one refused: run fingerprint [0-9a-f]*, this run's $fp)" \
  "$WORK/world2.out" || { cat "$WORK/world2.out"; fail "the world does not say why agent 2 is missing"; }
grep -h "missing" "$WORK/world2.out"
wait_bg stray2 30
[ "$BG_RC" -eq 3 ] || { cat "$WORK/stray2.out"; fail "the second stray exited $BG_RC, not 3"; }
echo OK
