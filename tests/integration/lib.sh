# Shared by the integration test scripts: paths, a private output directory, bounded waits, and
# cleanup of every process group a test starts. Source it; then use `start_bg NAME CMD...`,
# `wait_bg NAME TIMEOUT`, `fail MSG`, `final_metric CSV COLUMN`.
set -u
BIN=${BPE_BIN_DIR:?BPE_BIN_DIR not set (run through ctest)}
SRC=${BPE_SOURCE_DIR:?BPE_SOURCE_DIR not set (run through ctest)}
export CYCLONEDDS_URI="file://$SRC/deploy/cyclonedds/loopback.xml"
TEST_NAME=$(basename "$0" .sh)
WORK=$(mktemp -d "${TMPDIR:-/tmp}/bpe-it-$TEST_NAME.XXXXXX")
PARTITION="it_${TEST_NAME//-/_}_$$"
declare -A BG_PID=()

cleanup() {
  local rc=$?
  for name in "${!BG_PID[@]}"; do
    local pid=${BG_PID[$name]}
    if kill -0 "$pid" 2>/dev/null; then
      kill -TERM -- "-$pid" 2>/dev/null
      sleep 1
      kill -KILL -- "-$pid" 2>/dev/null
    fi
  done
  if { [ "$rc" -eq 0 ] || [ "$rc" -eq 77 ]; } && [ -z "${KEEP_WORK:-}" ]; then
    rm -rf "$WORK"
  else
    echo "work dir kept: $WORK"
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

fail() { echo "FAIL: $*" >&2; exit 1; }

# skip WHY: the test cannot run on this machine; exit 77 (registered as SKIP_RETURN_CODE 77, so
# that ctest reports it skipped, not passed).
skip() { echo "SKIP: $*"; exit 77; }

# start_bg NAME CMD...: runs CMD in its own process group, output in $WORK/NAME.out.
start_bg() {
  local name=$1; shift
  setsid "$@" >"$WORK/$name.out" 2>&1 &
  BG_PID[$name]=$!
}

# wait_bg NAME TIMEOUT: waits for NAME at most TIMEOUT seconds; its exit code in $BG_RC.
wait_bg() {
  local name=$1 timeout=$2 pid=${BG_PID[$1]} waited=0
  while kill -0 "$pid" 2>/dev/null; do
    if [ "$waited" -ge $((timeout * 10)) ]; then
      echo "--- $name still running after ${timeout}s; its output:"; tail -20 "$WORK/$name.out"
      fail "$name timed out"
    fi
    sleep 0.1; waited=$((waited + 1))
  done
  wait "$pid"; BG_RC=$?
  unset "BG_PID[$name]"
}

# run_launch NAME TIMEOUT ARGS...: bpe-launch in the background, waited for; exit code in $BG_RC.
run_launch() {
  local name=$1 timeout=$2; shift 2
  start_bg "$name" "$BIN/bpe-launch" "$@" --timeout "$timeout"
  wait_bg "$name" $((timeout + 20))
}

# final_metric CSV COLUMN: the value of COLUMN in the last row of CSV.
final_metric() {
  python3 - "$1" "$2" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
print(rows[-1][sys.argv[2]])
PY
}

# first_metric CSV COLUMN: the value of COLUMN in the first row of CSV.
first_metric() {
  python3 - "$1" "$2" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
print(rows[0][sys.argv[2]])
PY
}

# less_than A B: succeeds when A < B (floating point).
less_than() { python3 -c "import sys; sys.exit(0 if float('$1') < float('$2') else 1)"; }

# require_rejects NETWORK_JSON MIN_KINDS [KIND...]: prints the rejected samples of network.json by
# kind (summed over the processes and the monitor); fails unless some were rejected, in at least
# MIN_KINDS kinds, including every KIND named.
require_rejects() {
  python3 - "$@" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
min_kinds, need = int(sys.argv[2]), sys.argv[3:]
kinds = {}
for by_kind in [p["rejected_by_kind"] for p in j["processes"]] + [j["monitor_rejected_by_kind"]]:
    for k, v in by_kind.items():
        kinds[k] = kinds.get(k, 0) + v
print("rejected by kind:", kinds, "total", j["totals"]["rejected"])
missing = [k for k in need if kinds.get(k, 0) == 0]
if missing:
    print("missing:", missing)
ok = j["totals"]["rejected"] > 0 and sum(1 for v in kinds.values() if v) >= min_kinds
sys.exit(0 if ok and not missing else 1)
PY
}

# dashboard_url LOG: the dashboard address the monitor prints into LOG (waits up to 20 s; fails
# when none comes).
dashboard_url() {
  local port=""
  for _ in $(seq 1 200); do
    port=$(grep -o 'dashboard: http://127.0.0.1:[0-9]*' "$1" | head -1 | sed 's/.*://')
    [ -n "$port" ] && break
    sleep 0.1
  done
  [ -n "$port" ] || { cat "$1" >&2; fail "the monitor printed no dashboard address"; }
  echo "http://127.0.0.1:$port"
}

# under_way LAUNCH_OUT NAME OUT: the pid of bpe-launch's process NAME (world, agent-2, ...) once
# the world of the run writing OUT has started; empty after 30 s.
under_way() {
  local launch_out=$1 name=$2 out=$3 pid=""
  for _ in $(seq 1 300); do
    pid=$(sed -n "s/^  started $name: pid \\([0-9]*\\)\$/\\1/p" "$launch_out")
    [ -n "$pid" ] && grep -q "starting" "$out/logs/world.log" 2>/dev/null && break
    pid=""
    sleep 0.1
  done
  echo "$pid"
}
