#!/usr/bin/env bash
# install.sh BUILD PREFIX: cmake --install BUILD into a fresh PREFIX, then checks the layout.
set -euo pipefail
build="$1" prefix="$2"
rm -rf "$prefix"
cmake --install "$build" --prefix "$prefix" >/dev/null
fail=0
for f in bin/bpe bin/bpe-sim bin/bpe-launch bin/bpe-suite bin/bpe-world bin/bpe-agent bin/bpe-leader \
         bin/bpe-monitor lib/libbpe_core.a lib/libbpe_scenario.a lib/libbpe_runtime.a \
         lib/libbpe_dds.a lib/libbpe_idl.a lib/cmake/bpe/bpeConfig.cmake \
         lib/cmake/bpe/bpeConfigVersion.cmake lib/cmake/bpe/bpeTargets.cmake \
         lib/cmake/bpe/bpeCoreTargets.cmake lib/pkgconfig/bpe-core.pc \
         include/bpe/core/graph.hpp include/bpe/scenario/version.hpp include/bpe/idl/bpe.h \
         include/bpe/runtime/simulator.hpp include/bpe/dds/dds_bus.hpp \
         share/bpe/scenarios/paper-closed-loop.yaml share/bpe/scenarios/generate.py \
         share/bpe/suites/smoke.yaml share/bpe/cyclonedds/loopback.xml \
         share/bpe/security/make-credentials.sh share/doc/bpe/README.md \
         share/doc/bpe/library.md share/bash-completion/completions/bpe; do
  [ -e "$prefix/$f" ] || { echo "missing: $f" >&2; fail=1; }
done
# Nothing installed may point back into the build or source tree.
if grep -rl -e "$build" -e "$(cd "$(dirname "$0")/../.." && pwd)" "$prefix/lib/cmake" \
     "$prefix/lib/pkgconfig" >&2; then
  echo "installed CMake or pkg-config files name the build or source tree" >&2
  fail=1
fi
[ "$fail" -eq 0 ] && echo "installed into $prefix"
exit "$fail"
