#!/usr/bin/env bash
# DDS Security permissions: with an agent's credentials a participant cannot create a writer of
# the world's topics (clock, truth, sensing, the world's status) nor of another agent's estimate;
# it can create those of its own (its estimate partition, commands). The world's credentials,
# the other way round. Cyclone's access control plugin refuses the writer locally; the remote
# side of the same check is in secure_rogue_rejected.sh (forged permissions).
DOMAIN=${1:-51}
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/secure_lib.sh"
make_credentials "$WORK/cred" --agents 4 --leader 1
P=$PARTITION
try() {  # try IDENTITY: the probe's writer lines
  "$BIN/bpe-secure-probe" --domain "$DOMAIN" --partition "$P" --security-dir "$WORK/cred" \
    --identity "$1" --try-writers 2>"$WORK/$1.err" | tee "$WORK/$1.out" ||
    { cat "$WORK/$1.err"; fail "bpe-secure-probe failed as $1"; }
}
expect() {  # expect IDENTITY TOPIC PARTITION created|refused
  grep -q "^writer $2 $3: $4" "$WORK/$1.out" || fail "$1: writer $2 in $3 is not $4"
}
try agent-2
for tp in "bpe_clock $P" "bpe_truth $P" "bpe_sensing $P.sensing.0" "bpe_estimate $P.estimate.0" \
          "bpe_status $P.status.1000"; do
  expect agent-2 $tp refused
done
grep -qi "refused (.*not allowed by security" "$WORK/agent-2.out" ||
  fail "refusals are not Cyclone's 'not allowed by security'"
expect agent-2 bpe_estimate "$P.estimate.1" created
expect agent-2 bpe_command "$P" created
try world
for tp in "bpe_clock $P" "bpe_truth $P" "bpe_sensing $P.sensing.0" "bpe_status $P.status.1000"; do
  expect world $tp created
done
for tp in "bpe_command $P" "bpe_estimate $P.estimate.0" "bpe_estimate $P.estimate.1"; do
  expect world $tp refused
done
echo OK
