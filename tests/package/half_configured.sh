#!/usr/bin/env bash
# half_configured.sh SOURCE: `./bpe build` on a tree whose configure stopped half way (a missing
# package, an interrupt: CMakeCache.txt names Ninja, build.ninja was never written) configures it
# again, says so, and keeps the cache's settings, instead of handing ninja a tree it cannot load.
# Works on a copy of the tracked files (the source tree's own build/ is not touched).
set -euo pipefail
src="$1"
work=$(mktemp -d "${TMPDIR:-/tmp}/bpe-half-configured.XXXXXX")
trap 'rm -rf "$work"' EXIT
git -C "$src" ls-files -z | (cd "$src" && tar --null -T - -cf -) | tar -xf - -C "$work"
cd "$work"
cmake --preset release --no-warn-unused-cli -DBPE_HALF_CONFIGURED_MARK=kept >/dev/null
rm build/release/build.ninja  # what a configure that failed before its generation step leaves
[ -f build/release/CMakeCache.txt ] || { echo "FAIL: no cache to start from" >&2; exit 1; }
# No compiling: a `ninja` first on PATH that succeeds when the tree has its build.ninja (as the
# real one loads it) and fails as the real one does otherwise.
mkdir shim
cat >shim/ninja <<'SH'
#!/bin/sh
[ "$1" = "-C" ] && [ -f "$2/build.ninja" ] && { echo "ninja: no work to do."; exit 0; }
echo "ninja: error: loading 'build.ninja': No such file or directory" >&2
exit 1
SH
chmod +x shim/ninja
if ! PATH="$work/shim:$PATH" ./bpe build >out.txt 2>&1; then
  cat out.txt >&2
  echo "FAIL: ./bpe build failed on a half-configured tree" >&2
  exit 1
fi
grep -q "was not configured to the end: configuring it again" out.txt ||
  { cat out.txt >&2; echo "FAIL: ./bpe did not say it configured the tree again" >&2; exit 1; }
[ -f build/release/build.ninja ] || { echo "FAIL: build.ninja still missing" >&2; exit 1; }
grep -q "^BPE_HALF_CONFIGURED_MARK:UNINITIALIZED=kept$" build/release/CMakeCache.txt ||
  { echo "FAIL: the cache's own settings were not kept" >&2; exit 1; }
echo "OK: configured again, settings kept"
