#!/usr/bin/env bash
# Does bpe-record keep up? Runs, with the recorder and without (--no-record):
#   a 4-vehicle lockstep run at full speed (the paper's closed loop, 10 s at 100 Hz), and
#   a 32-vehicle real-time run at 50 Hz (a generated ring, 5 s),
# and prints per run the wall time, the recorder's line (stored / not stored / lost by DDS), its
# CPU time, and the recording's size per vehicle-second. Usage: record/measure.sh [BIN_DIR] [DOMAIN]
set -eu
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BIN=${1:-$ROOT/build/release/bin}
DOMAIN=${2:-67}
export CYCLONEDDS_URI="file://$ROOT/deploy/cyclonedds/loopback.xml"
WORK=$(mktemp -d "${TMPDIR:-/tmp}/bpe-record-measure.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
python3 "$ROOT/scenarios/generate.py" ring 32 --rate 50 --duration 5 --out "$WORK/ring32.yaml" >/dev/null
measure() {  # NAME VEHICLES SECONDS ARGS...
  local name=$1 n=$2 secs=$3; shift 3
  for rec in on off; do
    local out="$WORK/$name-$rec" extra=()
    [ "$rec" = off ] && extra=(--no-record)
    local t0 t1
    t0=$(date +%s.%N)
    "$BIN/bpe-launch" "$@" --domain "$DOMAIN" --out "$out" --quiet --timeout 120 "${extra[@]}" \
      >"$out.log" 2>&1 || echo "$name (record $rec): run incomplete: $(grep -m1 FAILED "$out.log")"
    t1=$(date +%s.%N)
    printf '%s, recorder %s: wall %.2f s\n' "$name" "$rec" "$(echo "$t1 - $t0" | bc)"
    if [ "$rec" = on ]; then
      sed 's/^/  /' "$out/logs/record.log"
      grep -E '^    record ' "$out/logs/launcher.log" | sed 's/^   //'
      local bytes
      bytes=$(stat -c %s "$out/run.db3")
      printf '  %d bytes, %.1f kB per vehicle-second\n' "$bytes" \
        "$(echo "$bytes / ($n * $secs) / 1000" | bc -l)"
    fi
  done
}
measure "lockstep 4 vehicles 10 s 100 Hz" 4 10 "$ROOT/scenarios/paper-closed-loop.yaml" \
  --mode lockstep --duration 10
measure "real time 32 vehicles 5 s 50 Hz" 32 5 "$WORK/ring32.yaml" --mode realtime
echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
