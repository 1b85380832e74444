#!/usr/bin/env bash
# A LAN on one machine: five network namespaces ("machines", one veth each) on a bridge in a sixth
# ("switch"), whose nftables rule drops LOSS % of the IP packets between machines; Cyclone DDS
# with unicast discovery (deploy/cyclonedds/lan-unicast.xml), no multicast. m1 runs world and
# monitor, m2 the leader, m3..m5 agents 2..4. Proves:
#  - lockstep over the lossy LAN gives a timeseries.csv byte-identical to bpe-sim's sampled model
#    (DDS's reliable protocol repairs every wire loss);
#  - real time at 50 Hz over the lossy LAN runs to the end (every process exits 0) and converges
#    (final err_p below half the initial; BPE_LAN_RT_STRICT=1 asks for the no-loss bound);
#  - real time at 50 Hz over the same LAN without loss converges.
# Skips if namespaces or nftables are not available.
DOMAIN=${1:-37}
source "$(dirname "$0")/lib.sh"
SCEN="$SRC/scenarios/paper-closed-loop.yaml"
LOSS=${BPE_LAN_LOSS:-10}  # % of the IP packets crossing the switch dropped
NS="bpelan$$"  # namespaces $NS-sw, $NS-m1 .. $NS-m5
MACHINES=(1 2 3 4 5)

lan_down() {
  local m
  for m in sw "${MACHINES[@]/#/m}"; do ip netns del "$NS-$m" 2>/dev/null; done
}
# Every process first (lib.sh's cleanup, in a subshell as it exits), then the namespaces.
lan_exit() {
  local rc=$?
  ( (exit "$rc"); cleanup )
  lan_down
  exit "$rc"
}
trap lan_exit EXIT

command -v ip >/dev/null && command -v nft >/dev/null ||
  skip "ip or nft not installed"
# Leftovers of an earlier run that was killed before its trap ran.
for ns in $(ip netns list 2>/dev/null | grep -o '^bpelan[0-9]*-[a-z0-9]*'); do
  pid=${ns#bpelan}; pid=${pid%%-*}
  kill -0 "$pid" 2>/dev/null || ip netns del "$ns" 2>/dev/null
done
ip netns add "$NS-sw" 2>/dev/null || skip "cannot create network namespaces"
ip -n "$NS-sw" link add br0 type bridge && ip -n "$NS-sw" link set br0 up ||
  skip "cannot create a bridge in a namespace"
ip netns exec "$NS-sw" nft -f - <<'EOF' || skip "nftables bridge filtering not available"
table bridge bpe_lan {
  counter passed {}
  counter dropped {}
  chain through {
    type filter hook forward priority 0; policy accept;
  }
}
EOF
for m in "${MACHINES[@]}"; do
  ip netns add "$NS-m$m" &&
    ip link add eth0 netns "$NS-m$m" type veth peer name p$m netns "$NS-sw" &&
    ip -n "$NS-sw" link set p$m master br0 up &&
    ip -n "$NS-m$m" link set lo up &&
    ip -n "$NS-m$m" addr add 10.77.0.$m/24 dev eth0 &&
    ip -n "$NS-m$m" link set eth0 up || fail "cannot set up machine m$m"
done

# set_loss PCT: the switch drops PCT % of the IP packets between machines.
set_loss() {
  ip netns exec "$NS-sw" nft -f - <<EOF || fail "cannot set the drop rule"
flush chain bridge bpe_lan through
add rule bridge bpe_lan through ip saddr 10.77.0.0/24 numgen random mod 100 < $1 counter name dropped drop
add rule bridge bpe_lan through ip saddr 10.77.0.0/24 counter name passed
EOF
}
# counts: "dropped passed" packets so far.
counts() {
  local c
  for c in dropped passed; do
    ip netns exec "$NS-sw" nft list counter bridge bpe_lan $c | grep -o 'packets [0-9]*' |
      cut -d' ' -f2
  done | tr '\n' ' '
}

# on M NAME PROGRAM ARGS...: PROGRAM on machine M. lan-unicast.xml takes four peers: m1 (world
# and monitor) lists itself and m2..m4, every other machine the four others, so that only the
# pair m1-m5 is discovered from one side (m5's probes, which m1 answers).
on() {
  local m=$1 name=$2 prog=$3 j k=0 peers=()
  shift 3
  for j in "${MACHINES[@]}"; do
    if { [ "$m" = 1 ] && [ "$j" != 5 ]; } || { [ "$m" != 1 ] && [ "$j" != "$m" ]; }; then
      peers+=("BPE_DDS_PEER$((++k))=10.77.0.$j")
    fi
  done
  start_bg "$name" ip netns exec "$NS-m$m" env \
    CYCLONEDDS_URI="file://$SRC/deploy/cyclonedds/lan-unicast.xml" BPE_DDS_INTERFACE=eth0 \
    "${peers[@]}" "$BIN/$prog" "$@"
}

# run_lan TAG TIMEOUT ARGS...: one run over the LAN, outputs in $WORK/TAG; prints the packets the
# switch dropped meanwhile.
run_lan() {
  local tag=$1 timeout=$2 p before t0=$SECONDS
  shift 2
  local run=("$SCEN" "$@" --domain "$DOMAIN" --partition "${PARTITION}_$tag" --quiet)
  before=$(counts)
  on 1 "$tag-monitor" bpe-monitor "${run[@]}" --out "$WORK/$tag"
  on 2 "$tag-leader" bpe-leader "${run[@]}" --id 1
  for i in 2 3 4; do on $((i + 1)) "$tag-agent-$i" bpe-agent "${run[@]}" --id $i; done
  on 1 "$tag-world" bpe-world "${run[@]}"
  for p in world monitor leader agent-2 agent-3 agent-4; do
    wait_bg "$tag-$p" "$timeout"
    [ "$BG_RC" -eq 0 ] || { tail -20 "$WORK/$tag-$p.out"; fail "$tag: $p exited $BG_RC"; }
  done
  python3 - $before $(counts) "$tag" $((SECONDS - t0)) <<'PY'
import sys
d0, p0, d1, p1 = map(int, sys.argv[1:5])
d, p = d1 - d0, p1 - p0
print(f"{sys.argv[5]}: {sys.argv[6]} s, the switch dropped {d} of {d + p} IP packets"
      f" ({100.0 * d / max(d + p, 1):.1f}%)")
PY
}

# rt_report TAG: err_p from the scenario's initial value to the run's final one, and the monitor's
# network figures (samples over the neighbour links, overruns, processes lost).
rt_report() {
  python3 - "$WORK/$1" "$INITIAL" <<'PY'
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/timeseries.csv")))
j = json.load(open(sys.argv[1] + "/network.json"))
links = [f'{l["from"]}>{p["id"]}:{l["received"]}' for p in j["processes"] for l in p["links"]
         if l["from"] != "world"]
print(f"  err_p {float(sys.argv[2]):.3f} -> {float(rows[-1]['err_p']):.3f}, {len(rows)} rows,"
      f" estimates received {' '.join(links)}, overruns {j['totals']['overruns']}, lost {j['lost']}")
PY
}

# ---- Lockstep over the lossy LAN == bpe-sim, byte for byte.
OPTS=(--duration 3 --seed 7)
"$BIN/bpe-sim" "$SCEN" --time-model sampled "${OPTS[@]}" --quiet --out "$WORK/sim" \
  >"$WORK/sim.out" 2>&1 || { cat "$WORK/sim.out"; fail "bpe-sim failed"; }
INITIAL=$(first_metric "$WORK/sim/timeseries.csv" err_p)
set_loss "$LOSS"
run_lan ls 150 --mode lockstep "${OPTS[@]}"
cmp "$WORK/sim/timeseries.csv" "$WORK/ls/timeseries.csv" || {
  diff <(head -5 "$WORK/sim/timeseries.csv") <(head -5 "$WORK/ls/timeseries.csv")
  fail "lockstep over the lossy LAN: timeseries.csv differs from bpe-sim's"
}
echo "OK lockstep: $(wc -l <"$WORK/ls/timeseries.csv") lines identical to bpe-sim"

# ---- Real time at 50 Hz. err_p goes from 4.12 to 0.45-0.50 on loopback (bpe-launch, same
# options, 5 runs; bpe-sim 0.49) and to 0.45-0.76 over this LAN without loss (15 runs): the bound
# is twice the loopback worst.
# Over 10% loss: 0.44-1.12 in 4 runs (it diverged to 3.6-42 before the run clock kept its
# earliest origin and the world applied late commands to the intervals they were for); the bound
# there is half the initial error, the no-loss one with BPE_LAN_RT_STRICT=1.
RT=(--mode realtime --rate 50 --duration 4 --seed 7)
BOUND=1.0
run_lan rt 60 "${RT[@]}"
rt_report rt
last=$(final_metric "$WORK/rt/timeseries.csv" err_p)
LOSSY_BOUND=$(python3 -c "print(0.5 * float('$INITIAL'))")
[ -n "${BPE_LAN_RT_STRICT:-}" ] && LOSSY_BOUND=$BOUND
less_than "$last" "$LOSSY_BOUND" ||
  fail "real time over $LOSS% loss: final err_p $last >= $LOSSY_BOUND"
echo "OK real time over $LOSS% loss: every process ran to the end, err_p $last < $LOSSY_BOUND"

set_loss 0
run_lan rt0 60 "${RT[@]}"
rt_report rt0
last=$(final_metric "$WORK/rt0/timeseries.csv" err_p)
less_than "$last" "$INITIAL" || fail "real time, no loss: err_p did not decrease"
less_than "$last" "$BOUND" || fail "real time, no loss: final err_p $last >= $BOUND"
echo OK
