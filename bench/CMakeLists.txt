# Google Benchmark programs (measure only; decisions live in the tests). Not part of ctest.
find_package(benchmark REQUIRED)
add_executable(bpe-bench-core bench_core.cpp)
target_link_libraries(bpe-bench-core PRIVATE bpe::core bpe::runtime bpe::scenario
                      benchmark::benchmark bpe::warnings)
target_compile_definitions(bpe-bench-core PRIVATE BPE_BENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The measurement of the latency and fidelity targets (docs/math.md, docs/benchmarks.md).
add_executable(bpe-bench-fidelity fidelity.cpp)
target_link_libraries(bpe-bench-fidelity PRIVATE bpe::runtime bpe::scenario bpe::warnings)
target_compile_definitions(bpe-bench-fidelity PRIVATE BPE_BENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
