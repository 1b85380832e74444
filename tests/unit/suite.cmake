# tests of the suite area: suite files (bad files refused at the right line), run expansion
# (dotted keys, sweeps, the words leader/last/halves/leader_alone, per_scenario), figures,
# expectations, verdicts, exit codes, and the worker processes of in-process runs.
set(_suite_dir ${CMAKE_CURRENT_SOURCE_DIR})
bpe_add_test(NAME test_suite
  SOURCES ${_suite_dir}/test_suite_parse.cpp ${_suite_dir}/test_suite_expand.cpp
          ${_suite_dir}/test_suite_expect.cpp ${_suite_dir}/test_suite_workers.cpp
  LIBS bpe::suite bpe::report yaml-cpp
  LABELS unit suite)
# The shipped scenarios are found through BPE_SOURCE_DIR (set by ctest), else the configured tree.
target_compile_definitions(test_suite PRIVATE BPE_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The worker pool is internal to the suite library (suite/src).
target_include_directories(test_suite PRIVATE ${PROJECT_SOURCE_DIR}/suite/src)
