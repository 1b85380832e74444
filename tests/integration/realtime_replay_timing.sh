#!/usr/bin/env bash
# A real-time run over a real lossy network (a network namespace of its own whose `lo` drops 5%
# of the UDP datagrams, nftables: DDS repairs each loss after 100-200 ms, holding the writer's
# later samples behind it) is recorded and replayed with the run's own settings. Each vehicle's
# estimates carry what it had received of each link when it ran each tick (EstimateMsg::heard)
# and its run clock; the replay feeds every node the same at the same ticks, so its
# timeseries.csv reproduces the monitor's almost row for row. The replay under the scenario's
# link model (--link-model, what every real-time replay did before the timing was recorded)
# does not: the bound asserted below fails for it, and the test checks that it does.
DOMAIN=${1:-108}
source "$(dirname "$0")/lib.sh"
SCEN="$SRC/scenarios/paper-closed-loop.yaml"
LOSS=5
if ! unshare -n true 2>/dev/null; then
  skip "cannot create a network namespace here (unshare -n needs CAP_SYS_ADMIN)"
fi
command -v nft >/dev/null || skip "nft not installed"
command -v sqlite3 >/dev/null || skip "no sqlite3 shell"
LOSSY_LO='
  ip link set lo up || exit 90
  nft -f - <<EOF || exit 91
table inet bpe_lossy_lo {
  chain out {
    type filter hook output priority 0; policy accept;
    meta l4proto udp numgen random mod 100 < '$LOSS' counter drop
  }
}
EOF'
unshare -n bash -c "$LOSSY_LO" 2>/dev/null || skip "nftables filtering not available here"
# The run's writers wait for the recorder's readers before it starts (--recorder, at most 10 s;
# docs/recording.md); should the recording still miss the world's first ticks (a wait that timed
# out), it could not be replayed from the start: such a run is made again (at most 3 runs), since
# the property tested is the replay's. Each attempt is printed.
for attempt in 1 2 3; do
  rm -rf "$WORK/run"
  start_bg launch unshare -n bash -c "$LOSSY_LO"'
    "$@"; rc=$?
    nft list chain inet bpe_lossy_lo out | grep -o "packets [0-9]*"
    exit $rc' bash "$BIN/bpe-launch" "$SCEN" --mode realtime --rate 50 --duration 4 \
    --domain "$DOMAIN" --partition "${PARTITION}_$attempt" --out "$WORK/run" --quiet --timeout 60
  wait_bg launch 90
  [ "$BG_RC" -eq 0 ] || { cat "$WORK/launch.out"; fail "the real-time run exited $BG_RC"; }
  DB="$WORK/run/run.db3"
  [ -f "$DB" ] || fail "no $DB"
  dropped=$(sed -n 's/^packets \([0-9]*\)$/\1/p' "$WORK/launch.out")
  echo "run $attempt: datagrams dropped on lo: ${dropped:-?}"
  [ "${dropped:-0}" -gt 0 ] || { cat "$WORK/launch.out"; fail "the namespace's lo dropped nothing"; }
  truths=$(sqlite3 "$DB" "SELECT COUNT(DISTINCT tick) FROM samples WHERE topic_id = 3")
  firsts=$(sqlite3 "$DB" "SELECT COUNT(DISTINCT agent) FROM samples
                          WHERE topic_id = 1 AND tick = 0 AND sender = agent")
  [ "$truths" -eq 201 ] && [ "$firsts" -eq 4 ] && break
  echo "run $attempt: the recording holds the truth of $truths of the 201 ticks and the first" \
    "estimate of $firsts of the 4 vehicles (its readers matched late)"
  [ "$attempt" -lt 3 ] || fail "3 recordings in a row missed ticks of the run"
done

"$BIN/bpe-bag" replay "$DB" --out "$WORK/timed" >"$WORK/timed.out" 2>&1 ||
  { cat "$WORK/timed.out"; fail "replay failed"; }
cat "$WORK/timed.out"
grep -q "timing: the run's" "$WORK/timed.out" || fail "the replay did not use the recorded timing"
grep -q "warning:.*link model" "$WORK/timed.out" && fail "the replay fell back to the link model"
"$BIN/bpe-bag" replay "$DB" --link-model --out "$WORK/model" >"$WORK/model.out" 2>&1 ||
  { cat "$WORK/model.out"; fail "replay --link-model failed"; }
grep -q "timing: link model" "$WORK/model.out" || { cat "$WORK/model.out"; fail "no link model"; }

# Per row (the rows of the same time t), the largest difference of an agent's position error
# (err_p_i) between the replay and the run; the share of rows that agree to 1e-9 m; the median
# and largest difference; the final err_p.
compare() {
  python3 - "$WORK/run/timeseries.csv" "$1/timeseries.csv" <<'PY'
import csv, sys
run = {r["t"]: r for r in csv.DictReader(open(sys.argv[1]))}
rep = {r["t"]: r for r in csv.DictReader(open(sys.argv[2]))}
cols = [c for c in next(iter(run.values())) if c.startswith("err_p_")]
ts = sorted(set(run) & set(rep), key=float)
if len(ts) < 0.9 * len(run):
    sys.exit(f"only {len(ts)} of the run's {len(run)} rows in the replay")
diffs = [max(abs(float(run[t][c]) - float(rep[t][c])) for c in cols) for t in ts]
exact = sum(1 for d in diffs if d <= 1e-9)
print(f"{len(ts)} {exact / len(ts):.4f} {sorted(diffs)[len(diffs) // 2]:.3g} {max(diffs):.3g} "
      f"{float(rep[ts[-1]]['err_p']):.4g} {float(run[ts[-1]]['err_p']):.4g}")
PY
}
out_t=$(compare "$WORK/timed") || fail "$out_t"
out_m=$(compare "$WORK/model") || fail "$out_m"
read -r rows_t exact_t median_t max_t final_t final_run <<<"$out_t"
read -r rows_m exact_m median_m max_m final_m _ <<<"$out_m"
echo "recorded timing: $rows_t rows, $exact_t agree to 1e-9 m, |d err_p_i| median $median_t max $max_t, final err_p $final_t (run $final_run)"
echo "link model:      $rows_m rows, $exact_m agree to 1e-9 m, |d err_p_i| median $median_m max $max_m, final err_p $final_m"
# The bound: at least 90% of the rows the same to 1e-9 m (the others: ticks a vehicle skipped,
# whose row the monitor completed 0.5 s later with a newer estimate than the replay holds).
bound() { python3 -c "import sys; sys.exit(0 if float('$1') >= 0.9 else 1)"; }
bound "$exact_t" || fail "the replay with the recorded timing reproduces only $exact_t of the rows"
bound "$exact_m" && fail "the link-model replay meets the bound too ($exact_m): the test cannot tell"
echo OK
