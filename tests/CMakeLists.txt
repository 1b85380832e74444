find_package(GTest REQUIRED)
include(GoogleTest)

# bpe_add_test(NAME name SOURCES ... LIBS ...): one GoogleTest executable, its tests found by ctest.
function(bpe_add_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} bpe_test_support GTest::gtest_main bpe::warnings)
  # Escape the list separators so every label survives gtest_discover_tests' argument parsing.
  string(REPLACE ";" "\\;" _labels "${T_LABELS}")
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${_labels}"
                       ENVIRONMENT "BPE_SOURCE_DIR=${PROJECT_SOURCE_DIR};BPE_BIN_DIR=${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
endfunction()

add_library(bpe_test_support INTERFACE)
target_include_directories(bpe_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(bpe_test_support INTERFACE bpe::core GTest::gtest)

add_subdirectory(unit)
add_subdirectory(integration)
