# tests of the scenario area
bpe_add_test(NAME test_scenario
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_scenario.cpp
  LIBS bpe::scenario
  LABELS unit scenario)
# The shipped scenarios are found through BPE_SOURCE_DIR (set by ctest), else the configured tree.
target_compile_definitions(test_scenario PRIVATE BPE_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}")
bpe_add_test(NAME test_analysis_cache
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_analysis_cache.cpp
  LIBS bpe::scenario
  LABELS unit scenario)
target_compile_definitions(test_analysis_cache PRIVATE BPE_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}")
