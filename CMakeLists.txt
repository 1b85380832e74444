cmake_minimum_required(VERSION 3.25)
project(bpe VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(BPE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(BPE_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(BPE_BUILD_PYTHON "Build the Python module (pybind11; skipped with a message if not found)" ON)

# Warnings for our own targets only (third-party headers come in as SYSTEM).
add_library(bpe_warnings INTERFACE)
target_compile_options(bpe_warnings INTERFACE -Wall -Wextra -Wpedantic)
add_library(bpe::warnings ALIAS bpe_warnings)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
if(NOT TARGET CycloneDDS::ddsc)
  find_package(CycloneDDS REQUIRED)
endif()

# install() rules of the folders (cmake/BpeInstall.cmake; the package itself: cmake/BpePackage.cmake).
include(cmake/BpeInstall.cmake)

# The architecture, bottom up: math, scenario files, node logic, outputs, transport, programs.
add_subdirectory(core)       # bpe::core     Eigen only: graph, bearings, PE/BPE, observers, controller
add_subdirectory(scenario)   # bpe::scenario YAML scenario files -> validated Scenario
add_subdirectory(runtime)    # bpe::runtime  messages, Bus interface, in-memory bus, nodes, network emulation, simulator
add_subdirectory(dashboard)  # bpe::dashboard_page, _server  the formation page (formation.html, live dashboard)
add_subdirectory(report)     # bpe::report   timeseries.csv, summary.json, plots
add_subdirectory(idl)        # bpe::idl      IDL topics compiled with idlc
add_subdirectory(dds)        # bpe::dds      Cyclone DDS implementation of the Bus
add_subdirectory(sim)        # bpe-sim       in-process simulator program
add_subdirectory(world)      # bpe-world
add_subdirectory(agent)      # bpe-agent
add_subdirectory(leader)     # bpe-leader
add_subdirectory(monitor)    # bpe-monitor
add_subdirectory(launcher)   # bpe-launch    starts every process of a run
add_subdirectory(suite)      # bpe-suite     suites of scenarios x seeds x fault cases
add_subdirectory(record)     # bpe-record    records every sample of a run (SQLite); bpe-bag: info, replay, compare

if(BPE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(BPE_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(BPE_BUILD_PYTHON)
  add_subdirectory(python)   # bpe           the Python module (pybind11, numpy)
endif()

# The installed tree, the CMake package, pkg-config and the Debian package (CPack).
include(cmake/BpePackage.cmake)
