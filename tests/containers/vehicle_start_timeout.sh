#!/usr/bin/env bash
# A vehicle whose run never starts (no world: a peer never came up) leaves by itself, exit 2,
# --start-timeout + 10 s after its start, instead of waiting for ever (a container deployment
# otherwise hangs in `up`): the leader and an agent, in lockstep and in real time, on loopback.
DOMAIN=${1:-64}
source "$(dirname "$0")/../integration/lib.sh"
SCEN="$SRC/scenarios/paper-closed-loop.yaml"
for mode in lockstep realtime; do
  start_bg "leader-$mode" "$BIN/bpe-leader" "$SCEN" --mode "$mode" --domain "$DOMAIN" \
    --partition "${PARTITION}_$mode" --start-timeout 1
  start_bg "agent-$mode" "$BIN/bpe-agent" "$SCEN" --id 2 --mode "$mode" --domain "$DOMAIN" \
    --partition "${PARTITION}_$mode" --start-timeout 1
done
for mode in lockstep realtime; do
  for p in leader agent; do
    wait_bg "$p-$mode" 40
    [ "$BG_RC" -eq 2 ] || { cat "$WORK/$p-$mode.out"; fail "$p ($mode) exited $BG_RC, want 2"; }
    grep -q "the run did not start within 11 s" "$WORK/$p-$mode.out" ||
      { cat "$WORK/$p-$mode.out"; fail "$p ($mode) did not say why it left"; }
    echo "OK $p ($mode): $(grep -o 'the run did not start within 11 s' "$WORK/$p-$mode.out"), exit 2"
  done
done
