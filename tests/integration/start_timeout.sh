#!/usr/bin/env bash
# bpe-launch gives every process of the run the same start timeout: --start-timeout when given,
# else 30 s, and 1 s more per process beyond 30 (a 64-vehicle run on 2 cores did not come up in
# 30 s). The programs are stand-ins that write down their command line and exit: the launcher's
# plan is what is checked here; that a process honours --start-timeout is
# containers.vehicle_start_timeout.
DOMAIN=${1:-118}
source "$(dirname "$0")/lib.sh"
SHIMS="$WORK/bin"
mkdir -p "$SHIMS"
for prog in bpe-world bpe-agent bpe-leader bpe-monitor bpe-record; do
  cat >"$SHIMS/$prog" <<SH
#!/bin/sh
echo "$prog \$*" >>"$WORK/argv.\$\$"
SH
  chmod +x "$SHIMS/$prog"
done

# plan NAME SCENARIO [OPTS...]: launches the stand-ins; prints each one's --start-timeout value.
plan() {
  local name=$1 scen=$2
  shift 2
  rm -f "$WORK"/argv.*
  "$BIN/bpe-launch" "$scen" --mode lockstep --domain "$DOMAIN" --partition "${PARTITION}_$name" \
    --out "$WORK/$name" --bin-dir "$SHIMS" --timeout 20 "$@" >"$WORK/$name.out" 2>&1
  cat "$WORK"/argv.* >"$WORK/$name.argv" 2>/dev/null
  [ -s "$WORK/$name.argv" ] || { cat "$WORK/$name.out"; fail "$name: no process was started"; }
  sed -n 's/.* --start-timeout \([^ ]*\).*/\1/p' "$WORK/$name.argv" | sort -u
}
# expect NAME SCENARIO PROCESSES SECONDS [OPTS...]
expect() {
  local name=$1 scen=$2 procs=$3 secs=$4
  shift 4
  local got
  got=$(plan "$name" "$scen" "$@")
  [ "$(wc -l <"$WORK/$name.argv")" -eq "$procs" ] ||
    { cat "$WORK/$name.argv"; fail "$name: $(wc -l <"$WORK/$name.argv") processes, not $procs"; }
  [ "$got" = "$secs" ] || { cat "$WORK/$name.argv"; fail "$name: start timeout '$got', not $secs"; }
  [ "$(grep -c -- "--start-timeout $secs" "$WORK/$name.argv")" -eq "$procs" ] ||
    fail "$name: not every process has --start-timeout $secs"
  grep -q "start timeout $secs s" "$WORK/$name/logs/launcher.log" ||
    fail "$name: the launcher's log does not say the start timeout"
  echo "$name: $procs processes, --start-timeout $secs"
}

expect paper "$SRC/scenarios/paper-closed-loop.yaml" 7 30
expect given "$SRC/scenarios/paper-closed-loop.yaml" 7 7.5 --start-timeout 7.5
python3 "$SRC/scenarios/generate.py" ring 40 --out "$WORK/ring40.yaml" >/dev/null ||
  fail "cannot generate a 40-vehicle ring"
expect ring40 "$WORK/ring40.yaml" 43 43
"$BIN/bpe-launch" "$SRC/scenarios/paper-closed-loop.yaml" --start-timeout 0 --bin-dir "$SHIMS" \
  >"$WORK/zero.out" 2>&1 && fail "--start-timeout 0 was accepted"
grep -q -- "--start-timeout" "$WORK/zero.out" || { cat "$WORK/zero.out"; fail "--start-timeout 0: no message naming the option"; }
echo "PASS"
