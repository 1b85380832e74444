#!/usr/bin/env bash
# 20% loss between containers, at the kernel: nftables in agent 3's network namespace (entered
# from the host with nsenter, before the run starts) drops each DDS packet to or from it with
# probability 0.2 (UDP of the run's domain ports only: DNS is untouched). Real time at 100 Hz: the
# run completes (every process exits 0, the monitor's verdict complete), packets were dropped,
# and the closed loop converges (final err_p below half the initial and within 3x bpe-sim's).
DOMAIN=${1:-63}
source "$(dirname "$0")/lib.sh"
need_containers
command -v nft >/dev/null || skip "no nft"
command -v nsenter >/dev/null || skip "no nsenter"
SCEN="$SRC/scenarios/paper-closed-loop.yaml"
OPTS=(--rate 100 --duration 6)
sim_reference ls "$SCEN" "${OPTS[@]}"
compose_up lossy 90 "$SCEN" --out "$WORK/rt" --mode realtime --domain "$DOMAIN" "${OPTS[@]}" \
  --loss agent-3=0.2
show_run lossy
[ "$BG_RC" -eq 0 ] || fail "./bpe compose --up with 20% loss on agent-3 exited $BG_RC"
grep -q "agent-3: nftables in its network namespace drops 20% .*from before the start" "$WORK/lossy.out" ||
  fail "the loss rules were not in before the run started"
dropped=$(sed -n 's/.*agent-3: its loss rules dropped \([0-9]*\) DDS packets.*/\1/p' "$WORK/lossy.out")
[ -n "$dropped" ] && [ "$dropped" -gt 0 ] || fail "no packet dropped by the rules"
first=$(first_metric "$WORK/rt/timeseries.csv" err_p)
rt=$(final_metric "$WORK/rt/timeseries.csv" err_p)
ls=$(final_metric "$WORK/ls/timeseries.csv" err_p)
echo "err_p: initial $first, final $rt with 20% loss on agent 3 ($dropped packets dropped), lockstep $ls"
less_than "$rt" "$(python3 -c "print(0.5 * $first)")" || fail "err_p did not converge ($first -> $rt)"
less_than "$rt" "$(python3 -c "print(3 * $ls + 1e-3)")" || fail "err_p $rt > 3 x lockstep $ls"
echo OK
