find_package(GTest REQUIRED)
include(GoogleTest)

# bpe_add_test(NAME name SOURCES ... LIBS ... LABELS ...): one GoogleTest executable, its tests found
# by ctest. gtest_discover_tests (CMake 3.25) flattens list-valued properties, so the labels are
# joined into one ("unit-observers": `ctest -L observers` and `ctest -L unit` both match it) and the
# source and binary folders are compiled in (BPE_SOURCE_DIR_DEFAULT, BPE_BIN_DIR_DEFAULT) besides
# the BPE_SOURCE_DIR environment variable.
function(bpe_add_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  set_property(GLOBAL APPEND PROPERTY BPE_UNIT_TEST_TARGETS ${T_NAME})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} bpe_test_support GTest::gtest_main bpe::warnings)
  target_compile_definitions(${T_NAME} PRIVATE BPE_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}"
                             BPE_BIN_DIR_DEFAULT="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  list(JOIN T_LABELS "-" _label)
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS "${_label}" ENVIRONMENT "BPE_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

add_library(bpe_test_support INTERFACE)
target_include_directories(bpe_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(bpe_test_support INTERFACE bpe::core GTest::gtest)

add_subdirectory(unit)
add_subdirectory(integration)
add_subdirectory(fuzz)
add_subdirectory(package)   # the installed tree, the CMake package, the .deb
add_subdirectory(containers)

# `cmake --build ... --target bpe_unit_tests` builds every GoogleTest program and nothing else
# (the sanitizer pass of .ci/run).
get_property(_bpe_unit_tests GLOBAL PROPERTY BPE_UNIT_TEST_TARGETS)
add_custom_target(bpe_unit_tests DEPENDS ${_bpe_unit_tests})
