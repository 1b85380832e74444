#!/usr/bin/env bash
# The programs' command lines: --version, and options that override scenario values refused with
# a plain message and a non-zero exit before anything starts (no DDS participant is created).
set -euo pipefail
: "${BPE_SOURCE_DIR:?}" "${BPE_BIN_DIR:?}"
scenario="$BPE_SOURCE_DIR/scenarios/paper-closed-loop.yaml"
version=$(sed -n 's/^project(bpe VERSION \([0-9.]*\).*/\1/p' "$BPE_SOURCE_DIR/CMakeLists.txt")
fail() { echo "FAIL: $*" >&2; exit 1; }

for p in bpe-sim bpe-launch bpe-suite bpe-world bpe-agent bpe-leader bpe-monitor; do
  out=$("$BPE_BIN_DIR/$p" --version) || fail "$p --version exited $?"
  [ "$out" = "$p (bpe $version)" ] || fail "$p --version printed '$out'"
done
[ "$("$BPE_SOURCE_DIR/bpe" --version)" = "bpe $version" ] || fail "./bpe --version"

# refused VALUE MESSAGE PROGRAM ARGS...: exits non-zero and says MESSAGE on stderr.
refused() {
  local message=$1
  shift
  local err rc=0
  err=$("$@" 2>&1 >/dev/null) || rc=$?
  [ "$rc" -ne 0 ] || fail "$* exited 0"
  grep -qF -- "$message" <<<"$err" || fail "$*: expected '$message', got: $err"
}
refused "--rate: must be a number > 0, got -5" "$BPE_BIN_DIR/bpe-sim" "$scenario" --rate -5
refused "--rate: must be a number, got fast" "$BPE_BIN_DIR/bpe-sim" "$scenario" --rate fast
refused "--duration: must be a number > 0, got 0" "$BPE_BIN_DIR/bpe-sim" "$scenario" --duration 0
refused "--rate: must be a number > 0, got -5" "$BPE_BIN_DIR/bpe-launch" "$scenario" --rate -5
refused "--duration: must be a number > 0, got inf" "$BPE_BIN_DIR/bpe-launch" "$scenario" --duration inf
refused "--rate: must be a number > 0, got 0" "$BPE_BIN_DIR/bpe-world" "$scenario" --rate 0
echo "command lines: ok"
