#!/usr/bin/env bash
# A real-time run with the live dashboard (bpe-launch --dashboard): its JSON endpoint fills and
# moves on while the run goes, headless Chromium loads the page and draws every vehicle, the
# error curves and the link table (checked in the DOM it dumps; a screenshot is kept in
# Testing/dashboard/ of the build directory), the page keeps the final state after the run
# (finished, a link to the outputs), and the outputs have formation.html and trajectories.png.
# Skipped (77) without chromium.
DOMAIN=${1:-70}
source "$(dirname "$0")/lib.sh"
command -v chromium >/dev/null || skip "chromium is not installed"
command -v curl >/dev/null || skip "curl is not installed"
SCEN="$SRC/scenarios/paper-closed-loop.yaml"
SHOTS="$BIN/../Testing/dashboard"
mkdir -p "$SHOTS"

start_bg run "$BIN/bpe-launch" "$SCEN" --mode realtime --rate 50 --duration 8 --domain "$DOMAIN" \
  --partition "$PARTITION" --out "$WORK/out" --dashboard 0 --dashboard-linger 120 --timeout 60
URL=$(dashboard_url "$WORK/run.out") || exit 1
state() { curl -sf --max-time 5 "$URL/api/state" > "$WORK/state$1.json" || fail "GET /api/state failed"; }
# progress t and curve points of a state file
progress() {
  python3 - "$1" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
print(j["head"].get("progress", {}).get("t", 0), len(j["series"]["t"]), len(j["positions"]["t"]),
      len(j["head"].get("links", [])), j["head"].get("progress", {}).get("finished", False))
PY
}
# Two states while the run goes: the second one further on.
for _ in $(seq 1 100); do
  state 1
  read -r t1 n1 _ _ _ < <(progress "$WORK/state1.json")
  python3 -c "import sys; sys.exit(0 if float('$t1') > 0 else 1)" && break
  sleep 0.1
done
# Server-Sent Events at a few Hz: several events in 2 s, the first with the whole run.
curl -sN --max-time 2 "$URL/api/events" > "$WORK/events.txt"
events=$(grep -c '^data: ' "$WORK/events.txt")
echo "events in 2 s: $events"
[ "$events" -ge 2 ] || fail "fewer than 2 events in 2 s"
state 2
read -r t2 n2 p2 l2 f2 < <(progress "$WORK/state2.json")
echo "live: t $t1 -> $t2, curve points $n1 -> $n2, positions $p2, links $l2"
less_than "$t1" "$t2" || fail "the dashboard's time did not move on ($t1 -> $t2)"
[ "$n2" -gt "$n1" ] || fail "no new curve points ($n1 -> $n2)"

# The page in headless Chromium, while the run goes (?once: one /api/state, so that the page
# ends loading; the live events are loaded below, once the run is over).
dom() {
  timeout 60 chromium --headless --no-sandbox --disable-gpu --disable-dev-shm-usage \
    --user-data-dir="$WORK/chromium" --virtual-time-budget=3000 "$@" 2>>"$WORK/chromium.err"
}
check_page() {
python3 - "$1" 4 <<'PY' || fail "the page $1 is not filled"
import re, sys
html, n = open(sys.argv[1]).read(), int(sys.argv[2])
count = int(re.search(r'id="vehicles" data-count="(\d+)"', html).group(1))
points = int(re.search(r'id="curve" data-points="(\d+)"', html).group(1))
links = re.search(r'<table id="links">.*?<tbody>(.*?)</tbody>', html, re.S).group(1).count("<tr>")
procs = re.search(r'<table id="processes">.*?<tbody>(.*?)</tbody>', html, re.S).group(1).count("<tr>")
print(f"page: {count} vehicles drawn, {points} curve points, {links} links, {procs} processes")
ok = count == n and points > 0 and links > 0 and procs > 0
sys.exit(0 if ok else 1)
PY
}
dom --dump-dom "$URL/?once" > "$WORK/page.html" || fail "chromium could not load the page"
check_page "$WORK/page.html"

# After the run: the final state is served, and the outputs have the static views.
for _ in $(seq 1 300); do
  [ -f "$WORK/out/formation.html" ] && grep -q 'dashboard: serving the final state' "$WORK/run.out" && break
  sleep 0.1
done
state 3
read -r t3 n3 _ _ f3 < <(progress "$WORK/state3.json")
echo "final: t $t3, curve points $n3, finished $f3"
[ "$f3" = "True" ] || fail "the final state does not say finished"
# The live page (Server-Sent Events) after the run: the final state, a link to the outputs.
dom --dump-dom "$URL/" > "$WORK/final.html" || fail "chromium could not load the page"
check_page "$WORK/final.html"
grep -q '<span id="status">finished</span>' "$WORK/final.html" || fail "the page does not say finished"
grep -q "outputs: $WORK/out" "$WORK/final.html" || fail "the page does not name the outputs"
dom --screenshot="$SHOTS/live.png" --window-size=1400,1000 "$URL/" >/dev/null || true
for f in formation.html trajectories.png errors.png; do
  [ -s "$WORK/out/$f" ] || fail "the outputs have no $f"
done
dom --dump-dom "file://$WORK/out/formation.html" > "$WORK/static.html"
grep -q 'id="vehicles" data-count="4"' "$WORK/static.html" || fail "formation.html draws no vehicles"
dom --screenshot="$SHOTS/formation.png" --window-size=1400,1000 "file://$WORK/out/formation.html" >/dev/null || true
kill -TERM -- "-${BG_PID[run]}" 2>/dev/null
wait_bg run 20
echo "screenshots in $SHOTS"
echo OK
