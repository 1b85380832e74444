#!/usr/bin/env bash
# deb.sh BUILD WORK VERSION: cpack makes bpe_VERSION_amd64.deb; it is unpacked with dpkg -x and
# its programs run from there: bpe-sim on an installed scenario, the bpe command, the Python
# module. Exits 77 (skipped) without dpkg.
set -euo pipefail
build="$1" work="$2" version="$3"
command -v dpkg >/dev/null || { echo "no dpkg: skipped"; exit 77; }
arch=$(dpkg --print-architecture)
deb="$build/bpe_${version}_${arch}.deb"
rm -rf "$work" "$deb"
mkdir -p "$work"
(cd "$build" && cpack -G DEB >"$work/cpack.log" 2>&1) || { cat "$work/cpack.log"; exit 1; }
[ -f "$deb" ] || { echo "cpack made no $deb:"; ls "$build"/*.deb; exit 1; }
depends=$(dpkg-deb -f "$deb" Depends)
for p in libyaml-cpp0.7 libspdlog1.10 libddsc0debian gnuplot-nox; do
  [[ "$depends" == *"$p"* ]] || { echo "Depends lacks $p: $depends"; exit 1; }
done
dpkg -x "$deb" "$work/root"
usr="$work/root/usr"
# Every shared library the programs link directly (NEEDED) is declared, by the package that
# ships it (the C and C++ runtimes are essential). One dpkg -S for all (each call reads every
# file list), by name: with merged /usr, ldd's path may not be the one the package lists.
triplet=$(gcc -dumpmachine)  # x86_64-linux-gnu: the native libraries, not the multilib ones
patterns=()
for prog in bpe-sim bpe-world; do
  for name in $(objdump -p "$usr/bin/$prog" | awk '$1 == "NEEDED" {print $2}'); do
    patterns+=("*/$triplet/$name")
  done
done
owners=$(dpkg -S "${patterns[@]}") || { echo "a library of the programs is in no package"; exit 1; }
for pkg in $(printf '%s\n' "$owners" | cut -d: -f1 | sort -u); do
  case "$pkg" in
    libc6|libgcc-s1|libstdc++6) ;;
    *) [[ "$depends" == *"$pkg"* ]] || { echo "a library is from $pkg, not in Depends: $depends"; exit 1; } ;;
  esac
done
"$usr/bin/bpe-sim" "$usr/share/bpe/scenarios/paper-closed-loop.yaml" --duration 1 --quiet \
  --out "$work/out" >"$work/sim.log"
head -1 "$work/out/timeseries.csv" | grep -q '^t,err_p,err_v,track_p,track_v,' ||
  { echo "bad timeseries.csv"; head -2 "$work/out/timeseries.csv"; exit 1; }
[ "$(wc -l <"$work/out/timeseries.csv")" -eq 102 ] || { echo "expected 101 rows"; exit 1; }
# The installed command: version, help (the commands only), exit codes, sim through it.
[ "$("$usr/bin/bpe" --version)" = "bpe $version" ] || { echo "bpe --version"; exit 1; }
# The help is read whole first: with pipefail, `bpe help | grep -q` fails whenever grep stops
# reading before bpe has written everything (SIGPIPE).
help=$("$usr/bin/bpe" help)
grep -q '^  bpe sim SCENARIO' <<<"$help" || { echo "bpe help: $help"; exit 1; }
if grep -q -e '\./bpe' -e '^  bpe \(test\|build\|package\)' <<<"$help"; then
  echo "the installed help names the source tree's commands"; exit 1
fi
if grep -q 'set -euo' <<<"$help"; then echo "help shows the script"; exit 1; fi
rc=0; "$usr/bin/bpe" frobnicate 2>/dev/null || rc=$?
[ "$rc" -eq 2 ] || { echo "unknown command: exit $rc"; exit 1; }
rc=0; "$usr/bin/bpe" sim "$usr/share/bpe/scenarios/paper-closed-loop.yaml" --rate -5 \
  2>"$work/rate.err" >/dev/null || rc=$?
[ "$rc" -eq 2 ] && grep -q 'must be a number > 0, got -5' "$work/rate.err" ||
  { echo "--rate -5: exit $rc, $(cat "$work/rate.err")"; exit 1; }
rc=0; "$usr/bin/bpe" test 2>/dev/null || rc=$?
[ "$rc" -eq 2 ] || { echo "installed bpe test: exit $rc"; exit 1; }
(cd "$work" && "$usr/bin/bpe" sim "$usr/share/bpe/scenarios/paper-decentralized.yaml" \
   --duration 0.5 --quiet --out "$work/out2" >/dev/null)
[ -f "$work/out2/summary.json" ] || { echo "bpe sim wrote no summary.json"; exit 1; }
[ -f "$usr/share/bash-completion/completions/bpe" ] || { echo "no bash completion"; exit 1; }
# The bash completion completes the commands.
words=$(bash -c 'source "$1"; COMP_WORDS=(bpe si); COMP_CWORD=1; _bpe; echo "${COMPREPLY[*]}"' _ \
  "$usr/share/bash-completion/completions/bpe")
[ "$words" = "sim" ] || { echo "completion of 'bpe si': '$words'"; exit 1; }
# The Python module, if it was built.
if [ -d "$usr/lib/python3/dist-packages" ]; then
  py=python3; [ -x /usr/bin/python3 ] && py=/usr/bin/python3  # Debian's, with python3-numpy
  PYTHONPATH="$usr/lib/python3/dist-packages" "$py" -c "
import bpe, sys
assert bpe.__version__ == sys.argv[1], bpe.__version__
r = bpe.simulate(sys.argv[2], duration=0.5)
assert len(r['t']) == 51, len(r['t'])
" "$version" "$usr/share/bpe/scenarios/paper-closed-loop.yaml"
fi
echo "$(basename "$deb"): $(du -k "$deb" | cut -f1) KiB, Depends: $depends"
