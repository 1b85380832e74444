#!/usr/bin/env bash
# Every file the dashboard's page loads is served by the monitor itself: each src/href of the
# live page is a local path that answers 200 with content, the page's script asks only for
# /api/... of the same server, and the run's formation.html loads nothing at all (its data and
# scripts are inlined). A short lockstep run; skipped (77) without curl.
DOMAIN=${1:-71}
source "$(dirname "$0")/lib.sh"
command -v curl >/dev/null || skip "curl is not installed"
SCEN="$SRC/scenarios/paper-closed-loop.yaml"
start_bg run "$BIN/bpe-launch" "$SCEN" --mode lockstep --duration 2 --domain "$DOMAIN" \
  --partition "$PARTITION" --out "$WORK/out" --dashboard 0 --dashboard-linger 60 --timeout 60
URL=$(dashboard_url "$WORK/run.out") || exit 1
curl -sf --max-time 10 "$URL/" > "$WORK/page.html" || fail "GET / failed"
python3 - "$WORK/page.html" > "$WORK/refs.txt" <<'PY' || fail "the page refers to a file elsewhere"
import re, sys
html = open(sys.argv[1]).read()
refs = re.findall(r'(?:src|href)\s*=\s*"([^"]*)"', html)
bad = [r for r in refs if not r.startswith("/") or r.startswith("//")]
for r in refs: print(r)
if bad or not refs:
    print("not local:", bad, file=sys.stderr); sys.exit(1)
PY
echo "the page loads: $(tr '\n' ' ' < "$WORK/refs.txt")"
while read -r ref; do
  code=$(curl -s -o "$WORK/asset" -w '%{http_code}' --max-time 10 "$URL$ref")
  [ "$code" = 200 ] && [ -s "$WORK/asset" ] || fail "$ref: HTTP $code"
done < "$WORK/refs.txt"
# The page's own script fetches only the same server's /api/ (no URL with a host).
curl -sf --max-time 10 "$URL/assets/formation.js" > "$WORK/formation.js" || fail "no formation.js"
python3 - "$WORK/formation.js" <<'PY' || fail "formation.js loads from elsewhere"
import re, sys
js = open(sys.argv[1]).read()
calls = re.findall(r"(?:fetch|EventSource)\(\s*'([^']*)'", js)
print("formation.js requests:", calls)
sys.exit(0 if calls and all(c.startswith("/api/") for c in calls) else 1)
PY
curl -sf --max-time 10 "$URL/api/state" | python3 -c "import json,sys; j=json.load(sys.stdin); assert j['n'] == 4" \
  || fail "/api/state is not the run's JSON"
for _ in $(seq 1 300); do
  [ -f "$WORK/out/formation.html" ] && break
  sleep 0.1
done
[ -f "$WORK/out/formation.html" ] || fail "no formation.html in the outputs"
python3 - "$WORK/out/formation.html" <<'PY' || fail "formation.html loads files"
import re, sys
html = open(sys.argv[1]).read()
refs = re.findall(r'<(?:script|link|img)[^>]*(?:src|href)\s*=', html)
print("formation.html:", len(html), "bytes,", len(refs), "external references")
sys.exit(0 if not refs and "window.BPE_DATA" in html else 1)
PY
kill -TERM -- "-${BG_PID[run]}" 2>/dev/null
wait_bg run 20
echo OK
