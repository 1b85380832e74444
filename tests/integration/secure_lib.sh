# Shared by the DDS Security tests (secure_*.sh), sourced after lib.sh: skips the test (exit 77,
# SKIP_RETURN_CODE) when openssl or Cyclone's security plugins are missing; make_credentials.
command -v openssl >/dev/null || { echo "SKIP: openssl is not installed"; exit 77; }
"$BIN/bpe-secure-probe" --check-plugins >"$WORK/plugins.out" 2>&1 ||
  { echo "SKIP: Cyclone DDS security plugins: $(cat "$WORK/plugins.out")"; exit 77; }

# make_credentials DIR ARGS...: deploy/security/make-credentials.sh for the test's partition and
# domain (ARGS: the process list, e.g. --agents 4 --leader 1, as bpe-launch passes it).
make_credentials() {
  local dir=$1; shift
  bash "$SRC/deploy/security/make-credentials.sh" --out "$dir" --partition "$PARTITION" \
    --domain "$DOMAIN" "$@" >"$WORK/credentials.out" 2>&1 ||
    { cat "$WORK/credentials.out"; fail "make-credentials.sh failed"; }
}

# ticks_per_s LOG: bpe-world's "finished after K ticks in S s (R ticks/s)", as "K ticks in S s".
ticks_line() { grep -o "finished after [0-9]* ticks in [0-9.]* s ([0-9]* ticks/s)" "$1" || true; }
