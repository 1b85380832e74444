# bpe::runtime: messages, Bus interface, in-memory bus, nodes, network emulation, simulator.
# Depends on bpe::core, bpe::scenario, Eigen, spdlog (once-per-kind rejection logs) and threads
# (the simulator steps the agents of large formations on several); no DDS.
add_library(bpe_runtime STATIC
  src/network_emulator.cpp
  src/validation.cpp
  src/in_memory_bus.cpp
  src/world_node.cpp
  src/agent_node.cpp
  src/central_estimator.cpp
  src/recorder.cpp
  src/link_stats.cpp
  src/simulator.cpp
  src/fault_metrics.cpp
  src/online_excitation.cpp
)
add_library(bpe::runtime ALIAS bpe_runtime)
target_include_directories(bpe_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(bpe_runtime PUBLIC bpe::core bpe::scenario
                      PRIVATE spdlog::spdlog Threads::Threads bpe::warnings)
target_compile_features(bpe_runtime PUBLIC cxx_std_20)

# Installed: bpe::runtime and its headers.
bpe_install_library(TARGET bpe_runtime EXPORT_NAME runtime)
bpe_install_headers(${CMAKE_CURRENT_SOURCE_DIR}/include)
