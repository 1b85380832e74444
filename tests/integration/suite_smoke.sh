#!/usr/bin/env bash
# bpe-suite end to end on suites/smoke.yaml in sim mode: exit 0, the three reports written,
# report.json with one entry per run (4 cases: 3 x 2 seeds + a 2-value sweep x 2 seeds = 10), each
# run's folder with its timeseries.csv, summary.json and formation.html (linked from report.md,
# report.html and report.json, its scripts in the suite's scripts/ folder). Then the exit codes of the other
# outcomes: a violated expectation (1), an expect_fail case that passes (1), a bad suite file (2,
# FILE:LINE); and the reports without gnuplot. In process only: no DDS.
set -u
BIN=${BPE_BIN_DIR:?BPE_BIN_DIR not set (run through ctest)}
SRC=${BPE_SOURCE_DIR:?BPE_SOURCE_DIR not set (run through ctest)}
WORK=$(mktemp -d "${TMPDIR:-/tmp}/bpe-it-suite_smoke.XXXXXX")
cleanup() {
  local rc=$?
  if [ "$rc" -eq 0 ]; then rm -rf "$WORK"; else echo "work dir kept: $WORK"; fi
  exit "$rc"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$BIN/bpe-suite" "$SRC/suites/smoke.yaml" --mode sim --jobs 2 --out "$WORK/out" >"$WORK/suite.out" 2>&1
rc=$?
cat "$WORK/suite.out"
[ "$rc" -eq 0 ] || fail "bpe-suite exited $rc on suites/smoke.yaml"
for f in report.json report.md report.html; do
  [ -s "$WORK/out/$f" ] || fail "$f missing"
done
python3 - "$WORK/out" <<'PY' || fail "report.json is not what the smoke suite gives"
import json, os, re, sys
out = sys.argv[1]
j = json.load(open(os.path.join(out, "report.json")))
runs = j["cases"]
assert len(runs) == 10, f"{len(runs)} runs in report.json, expected 10"
names = sorted({r["name"] for r in runs})
assert names == ["baseline", "latency-50ms", "loss-sweep", "partition-1s"], names
t = j["totals"]
assert t["pass"] == 10 and sum(t.values()) == 10, t
for r in runs:
    d = os.path.join(out, r["dir"])
    for f in ("timeseries.csv", "summary.json", "scenario.yaml"):
        assert os.path.isfile(os.path.join(d, f)), f"{d}/{f} missing"
    assert r["figures"]["final_err_p"] <= 1.1, r
    # Each case's formation page, linked from the reports, loading the suite's one copy of the
    # scripts (in process: no recording).
    assert r["page"] == r["dir"] + "/formation.html" and r["recording"] is None, r
    page = open(os.path.join(out, r["page"])).read()
    srcs = re.findall(r'<script src="([^"]+)"', page)
    assert len(srcs) == 3, srcs
    for s in srcs:
        assert os.path.isfile(os.path.normpath(os.path.join(d, s))), f"{r['page']}: no {s}"
    for report in ("report.md", "report.html"):
        assert r["page"] in open(os.path.join(out, report)).read(), f"{report} lacks {r['page']}"
sweep = [r for r in runs if r["name"] == "loss-sweep"]
assert sorted({r["sweep_value"] for r in sweep}) == ["0", "0.5"], sweep
part = [r for r in runs if r["name"] == "partition-1s"]
assert all(len(r["figures"]["reconverge_s"]) == 1 for r in part), part
print("report.json: 10 runs, 4 cases, all pass")
PY
if command -v gnuplot >/dev/null; then
  grep -q "<svg" "$WORK/out/report.html" || fail "gnuplot is installed but report.html has no plot"
fi
# The page of a case draws its vehicles from a file:// URL (where chromium is installed).
if command -v chromium >/dev/null; then
  page="$WORK/out/partition-1s/paper-closed-loop/seed-1/formation.html"
  timeout 60 chromium --headless --no-sandbox --disable-gpu --disable-dev-shm-usage \
    --user-data-dir="$WORK/chromium" --virtual-time-budget=3000 --dump-dom "file://$page" \
    >"$WORK/page.html" 2>"$WORK/chromium.err" || fail "chromium could not load $page"
  grep -q 'id="vehicles" data-count="4"' "$WORK/page.html" || fail "a case's formation.html draws no vehicles"
else
  echo "chromium not installed: the case pages' drawing is not checked"
fi

# A violated expectation: exit 1, and report.md lists it.
cat >"$WORK/tight.yaml" <<YAML
scenarios: [$SRC/scenarios/paper-closed-loop.yaml]
duration: 1
cases:
  - name: impossible
    expect: {final_err_p_max: 0.000001}
  - name: passes-but-should-not
    expect: {final_err_p_max: 100}
    expect_fail: true
YAML
# Without gnuplot (a program that does not exist) the reports are written without plots.
# --no-pages: no formation.html, none linked.
"$BIN/bpe-suite" "$WORK/tight.yaml" --out "$WORK/tight" --quiet --gnuplot "$WORK/no/gnuplot" \
  --no-pages >"$WORK/tight.out" 2>&1
rc=$?
[ "$rc" -eq 1 ] || { cat "$WORK/tight.out"; fail "a violated expectation gave exit $rc, expected 1"; }
grep -q "final_err_p .* > 1e-06" "$WORK/tight/report.md" || fail "report.md does not list the violation"
grep -q "unexpected-pass" "$WORK/tight/report.md" || fail "report.md does not list the unexpected pass"
[ -z "$(find "$WORK/tight" -name formation.html)" ] && [ ! -e "$WORK/tight/scripts" ] ||
  fail "--no-pages wrote pages"
grep -q '"page": null' "$WORK/tight/report.json" || fail "--no-pages: report.json names a page"
grep -q "gnuplot not found" "$WORK/tight.out" || { cat "$WORK/tight.out"; fail "no word on the missing gnuplot"; }
[ -s "$WORK/tight/report.html" ] || fail "report.html missing without gnuplot"
if grep -q "<svg" "$WORK/tight/report.html"; then fail "plots without gnuplot?"; fi

# A bad suite file: exit 2 and FILE:LINE: problem.
printf 'scenarios: [%s]\ncases:\n  - name: x\n    expect: {final_err_max: 1}\n' \
  "$SRC/scenarios/paper-closed-loop.yaml" >"$WORK/bad.yaml"
"$BIN/bpe-suite" "$WORK/bad.yaml" --out "$WORK/bad" >"$WORK/bad.out" 2>&1
rc=$?
[ "$rc" -eq 2 ] || { cat "$WORK/bad.out"; fail "a bad suite file gave exit $rc, expected 2"; }
grep -q "bad.yaml:4: unknown key 'final_err_max'" "$WORK/bad.out" || { cat "$WORK/bad.out"; fail "no FILE:LINE message"; }
echo OK
