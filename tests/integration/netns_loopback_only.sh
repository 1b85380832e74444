#!/usr/bin/env bash
# The paper scenario inside a fresh network namespace that has only `lo` runs and passes:
# nothing of a run needs another interface.
DOMAIN=${1:-35}
source "$(dirname "$0")/lib.sh"
SCEN="$SRC/scenarios/paper-closed-loop.yaml"
if ! unshare -n true 2>/dev/null; then
  skip "cannot create a network namespace here (unshare -n needs CAP_SYS_ADMIN)"
fi
start_bg launch unshare -n bash -c '
  ip link set lo up || exit 90
  ifaces=$(ip -o link show | awk -F": " "{print \$2}" | tr "\n" " ")
  [ "$ifaces" = "lo " ] || { echo "unexpected interfaces: $ifaces"; exit 91; }
  exec "$0" "$@"' "$BIN/bpe-launch" "$SCEN" --mode lockstep --duration 3 --domain "$DOMAIN" \
  --partition "$PARTITION" --out "$WORK/out" --quiet --timeout 90
wait_bg launch 110
[ "$BG_RC" -eq 0 ] || { cat "$WORK/launch.out"; fail "run in a lo-only namespace exited $BG_RC"; }
first=$(first_metric "$WORK/out/timeseries.csv" err_p)
last=$(final_metric "$WORK/out/timeseries.csv" err_p)
echo "err_p: $first -> $last"
less_than "$last" "$first" || fail "err_p did not decrease"
echo OK
