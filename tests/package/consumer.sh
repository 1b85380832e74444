#!/usr/bin/env bash
# consumer.sh EXAMPLE PREFIX WORK: builds examples/consumer against the installed PREFIX only
# (CMake package and pkg-config), runs it and the in-process simulation through the library.
set -euo pipefail
src="$1" prefix="$2" work="$3"
rm -rf "$work"
mkdir -p "$work"
# The package registry is not searched for bpe: PREFIX is (bpe_DIR checked below). No
# optimisation (empty build type): what is tested is the build against the package.
cmake -S "$src" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE= -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DBPE_CONSUMER_SIM=ON \
  ${CMAKE_CXX_COMPILER_LAUNCHER:+-DCMAKE_CXX_COMPILER_LAUNCHER=$CMAKE_CXX_COMPILER_LAUNCHER} \
  >"$work/configure.log" 2>&1 || { cat "$work/configure.log"; exit 1; }
grep -q "bpe 0\.[0-9.]* from $prefix/lib/cmake/bpe" "$work/configure.log" ||
  { echo "bpe was not found in $prefix:"; cat "$work/configure.log"; exit 1; }
# COMPONENTS core needs Eigen alone: configured again with every other dependency made unfindable.
cmake -S "$src" -B "$work/core-only" -G Ninja -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DBPE_CONSUMER_SIM=OFF \
  -DCMAKE_DISABLE_FIND_PACKAGE_yaml-cpp=ON -DCMAKE_DISABLE_FIND_PACKAGE_spdlog=ON \
  -DCMAKE_DISABLE_FIND_PACKAGE_nlohmann_json=ON -DCMAKE_DISABLE_FIND_PACKAGE_CLI11=ON \
  -DCMAKE_DISABLE_FIND_PACKAGE_CycloneDDS=ON -DCMAKE_DISABLE_FIND_PACKAGE_Threads=ON \
  >"$work/core-only.log" 2>&1 || { echo "COMPONENTS core needs more than Eigen:"; cat "$work/core-only.log"; exit 1; }
cmake --build "$work/build" >"$work/build.log" 2>&1 || { cat "$work/build.log"; exit 1; }
"$work/build/bpe-consumer"
"$work/build/bpe-consumer-sim" "$prefix/share/bpe/scenarios/paper-decentralized.yaml"
# A bad file: exit 2 with FILE:LINE: problem.
printf 'name: x\ndimension: 7\n' >"$work/bad.yaml"
rc=0
"$work/build/bpe-consumer-sim" "$work/bad.yaml" 2>"$work/bad.err" || rc=$?
[ "$rc" -eq 2 ] && grep -q "^$work/bad.yaml:[0-9]*: " "$work/bad.err" ||
  { echo "bad file: exit $rc, $(cat "$work/bad.err")"; exit 1; }

# pkg-config: bpe-core alone (Eigen), a graph and the Lemma 3 count.
cat >"$work/pc.cpp" <<'CPP'
#include <bpe/core/geometry.hpp>
#include <bpe/core/graph.hpp>
#include <cstdio>
int main() {
  const bpe::Graph g(4, {{0, 1}, {1, 2}, {2, 3}, {0, 3}});
  std::printf("lemma3 %d connected %d\n", bpe::lemma3_min_pe_edges(4, g.num_edges(), 3),
              g.connected() ? 1 : 0);
  return 0;
}
CPP
flags=$(PKG_CONFIG_PATH="$prefix/lib/pkgconfig" pkg-config --cflags --libs bpe-core)
# shellcheck disable=SC2086
g++ -O0 "$work/pc.cpp" -o "$work/pc" $flags
out=$("$work/pc")
[ "$out" = "lemma3 1 connected 1" ] || { echo "pkg-config program: $out"; exit 1; }
echo "consumer ok"
