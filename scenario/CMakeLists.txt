# bpe::scenario: YAML scenario files -> validated bpe::Scenario. Depends on bpe::core and yaml-cpp.
add_library(bpe_scenario STATIC
  src/analysis_cache.cpp
  src/scenario.cpp
  src/load.cpp
  src/write.cpp
  src/yaml_reader.cpp
)
add_library(bpe::scenario ALIAS bpe_scenario)
target_include_directories(bpe_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bpe_scenario PUBLIC bpe::core PRIVATE yaml-cpp bpe::warnings)
target_compile_features(bpe_scenario PUBLIC cxx_std_20)

# bpe/scenario/version.hpp: the project's version, for --version (command_line.hpp).
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/bpe/scenario/version.hpp @ONLY)
target_include_directories(bpe_scenario PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/include)

# Installed: bpe::scenario and its headers, with the generated version.hpp.
bpe_install_library(TARGET bpe_scenario EXPORT_NAME scenario)
bpe_install_headers(${CMAKE_CURRENT_SOURCE_DIR}/include)
bpe_install_headers(${CMAKE_CURRENT_BINARY_DIR}/include)
