# A project outside the bpe tree that uses the installed package:
#   cmake -S examples/consumer -B /tmp/consumer -DCMAKE_PREFIX_PATH=PREFIX && cmake --build /tmp/consumer
cmake_minimum_required(VERSION 3.25)
project(bpe_consumer LANGUAGES CXX)

# COMPONENTS core: bpe::core alone, which needs Eigen only.
find_package(bpe 0.1 CONFIG REQUIRED COMPONENTS core)
message(STATUS "bpe ${bpe_VERSION} from ${bpe_DIR}")

add_executable(bpe-consumer main.cpp)
target_link_libraries(bpe-consumer PRIVATE bpe::core)

# The whole package (scenario files, the in-process simulator), only if asked for: it needs
# yaml-cpp, spdlog, nlohmann_json, CLI11 and Cyclone DDS besides.
option(BPE_CONSUMER_SIM "Also build bpe-consumer-sim (find_package(bpe) with every target)" OFF)
if(BPE_CONSUMER_SIM)
  find_package(bpe 0.1 CONFIG REQUIRED)
  add_executable(bpe-consumer-sim sim.cpp)
  target_link_libraries(bpe-consumer-sim PRIVATE bpe::runtime bpe::scenario)
endif()
