#!/usr/bin/env bash
# 20% emulated loss and 50 ms latency on the neighbour links (scenario network block): the run
# still converges, and the delivery measured by the receivers is within a few % of configured.
DOMAIN=${1:-33}
source "$(dirname "$0")/lib.sh"
SCEN="$WORK/lossy.yaml"
# A copy of the paper's closed loop with its own network block (independent of other files).
python3 - "$SRC/scenarios/paper-closed-loop.yaml" "$SCEN" <<'PY'
import sys
text = open(sys.argv[1]).read()
lines = [l for l in text.splitlines() if not l.startswith("name:")]
lines.insert(0, "name: paper-closed-loop-lossy-it")
lines.append("network:\n  neighbor: {latency: 0.05, jitter: 0.0, loss: 0.2}")
open(sys.argv[2], "w").write("\n".join(lines) + "\n")
PY
run_launch launch 90 "$SCEN" --mode lockstep --duration 8 --domain "$DOMAIN" \
  --partition "$PARTITION" --out "$WORK/out" --quiet
[ "$BG_RC" -eq 0 ] || { cat "$WORK/launch.out"; fail "bpe-launch exited $BG_RC"; }
first=$(first_metric "$WORK/out/timeseries.csv" err_p)
last=$(final_metric "$WORK/out/timeseries.csv" err_p)
echo "err_p: $first -> $last"
less_than "$last" "$(python3 -c "print(0.1 * $first)")" || fail "err_p did not converge"
python3 - "$WORK/out/network.json" <<'PY' || fail "delivery differs from the configured loss"
import json, sys
j = json.load(open(sys.argv[1]))
rec = dlv = 0
for p in j["processes"]:
    for l in p["links"]:
        if l["from"] == "world" or l["configured"]["loss"] == 0:
            continue
        rec += l["received"]; dlv += l["delivered"]
assert rec > 0, "no neighbour link statistics"
ratio = dlv / rec
print(f"neighbour links: delivered {dlv}/{rec} = {ratio:.4f}, configured 0.8")
sys.exit(0 if abs(ratio - 0.8) < 0.03 else 1)
PY
echo OK
