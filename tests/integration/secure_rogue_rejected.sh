#!/usr/bin/env bash
# DDS Security against participants without valid credentials, in the run's domain and
# partition, during a secure lockstep run of the paper's closed loop:
#   - a plain participant (no credentials at all), and
#   - agent 2's real certificate with permissions that grant everything, signed by another CA,
# both read every topic and publish forged clocks ("finished"), truth, sensing, commands,
# estimates and statuses throughout. Neither receives a single sample, no reader matches their
# writers, and the run's timeseries.csv is byte-identical to bpe-sim's: none of their samples
# was accepted. And agent 2's real credentials, writing in agent 2's own partitions and in P
# (which its permissions allow) estimates, statuses and commands that claim to be agent 4's: the
# readers match them, and refuse every sample (the receiving half, OriginCheck in dds/security.hpp),
# counted in network.json. Control: a passive participant with the monitor's credentials does receive the
# run's samples (the probe's readers work).
DOMAIN=${1:-50}
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/secure_lib.sh"
SCEN="$SRC/scenarios/paper-closed-loop.yaml"
OPTS=(--duration 3 --seed 7)
make_credentials "$WORK/cred" --agents 4 --leader 1
# Another CA's credentials for the same run, and agent 2's permissions to do anything.
make_credentials "$WORK/forged" --agents 4 --leader 1
python3 - "$WORK/forged/agent-2/permissions.xml" <<'PY'
import re, sys
p = sys.argv[1]
s = open(p).read()
anything = ("<publish><topics><topic>*</topic></topics><partitions><partition>*</partition>"
            "</partitions></publish><subscribe><topics><topic>*</topic></topics><partitions>"
            "<partition>*</partition></partitions></subscribe>")
s = re.sub(r"(<domains>.*?</domains>).*?(</allow_rule>)", r"\1" + anything + r"\2", s, flags=re.S)
open(p, "w").write(s)
PY
openssl smime -sign -in "$WORK/forged/agent-2/permissions.xml" -text \
  -out "$WORK/forged/agent-2/permissions.p7s" -signer "$WORK/forged/ca_cert.pem" \
  -inkey "$WORK/forged/ca_key.pem" || fail "cannot sign the forged permissions"
"$BIN/bpe-sim" "$SCEN" --time-model sampled "${OPTS[@]}" --quiet --out "$WORK/sim" \
  >"$WORK/sim.out" 2>&1 || { cat "$WORK/sim.out"; fail "bpe-sim failed"; }

PROBE=("$BIN/bpe-secure-probe" --domain "$DOMAIN" --partition "$PARTITION" --duration 300)
start_bg plain "${PROBE[@]}"
start_bg forged "${PROBE[@]}" --security-dir "$WORK/cred" --identity agent-2 \
  --permissions-dir "$WORK/forged"
start_bg control "${PROBE[@]}" --security-dir "$WORK/cred" --identity monitor --passive
start_bg impostor "${PROBE[@]}" --security-dir "$WORK/cred" --identity agent-2 --impersonate 3
run_launch launch 120 "$SCEN" --mode lockstep "${OPTS[@]}" --domain "$DOMAIN" \
  --partition "$PARTITION" --out "$WORK/out" --secure --security-dir "$WORK/cred"
LAUNCH_RC=$BG_RC
for p in plain forged control impostor; do
  kill -TERM -- "-${BG_PID[$p]}" 2>/dev/null
  wait_bg "$p" 30
  [ "$BG_RC" -eq 0 ] || { cat "$WORK/$p.out"; fail "probe $p exited $BG_RC"; }
  echo "$p: $(grep '^probe:' "$WORK/$p.out")"
done
[ "$LAUNCH_RC" -eq 0 ] || { cat "$WORK/launch.out"; fail "bpe-launch exited $LAUNCH_RC"; }
for p in plain forged; do
  grep -q "^probe: received 0 samples; writers matched by 0 readers; readers matched 0 writers" \
    "$WORK/$p.out" || fail "the $p participant got in: $(grep '^probe:' "$WORK/$p.out")"
  grep -Eq "published [1-9][0-9]* rounds" "$WORK/$p.out" || fail "the $p participant published nothing"
done
grep -Eq "^probe: received [1-9][0-9]* samples" "$WORK/control.out" ||
  fail "control: the monitor's credentials received nothing"
grep -Eq "matched by [1-9][0-9]* readers" "$WORK/impostor.out" ||
  fail "impostor: agent 2's credentials did not reach a reader (the test proves nothing)"
grep -l "DDS Security: refused a estimate sample claiming id 3" "$WORK"/out/logs/*.log ||
  fail "nobody refused the impostor's estimates"
grep -l "DDS Security: refused a status sample claiming id 3" "$WORK"/out/logs/*.log ||
  fail "nobody refused the impostor's statuses"
grep -q "DDS Security: refused a command sample claiming id 3" "$WORK/out/logs/world.log" ||
  fail "the world did not refuse the impostor's commands"
require_rejects "$WORK/out/network.json" 1 "not from the claimed sender's writer (DDS Security)" ||
  fail "the refused samples are not counted in network.json"
cmp "$WORK/sim/timeseries.csv" "$WORK/out/timeseries.csv" ||
  fail "the secure run differs from bpe-sim: a forged sample was taken"
echo "OK: $(wc -l <"$WORK/out/timeseries.csv") lines identical to bpe-sim"
