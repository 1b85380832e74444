# tests of the runtime area: network emulation, validation, the lockstep tick protocol, the
# in-memory bus, the simulator's two time models, and the report files.
set(_rt_libs bpe::runtime bpe::scenario)
set(_rt_dir ${CMAKE_CURRENT_SOURCE_DIR})
bpe_add_test(NAME test_runtime_network_emulator
  SOURCES ${_rt_dir}/test_runtime_network_emulator.cpp LIBS ${_rt_libs} LABELS unit runtime)
bpe_add_test(NAME test_runtime_validation
  SOURCES ${_rt_dir}/test_runtime_validation.cpp ${_rt_dir}/test_runtime_boundary.cpp
  LIBS ${_rt_libs} LABELS unit runtime)
# The latency histogram is internal to the nodes (runtime/src).
target_include_directories(test_runtime_validation PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
bpe_add_test(NAME test_runtime_bus
  SOURCES ${_rt_dir}/test_runtime_bus.cpp LIBS ${_rt_libs} LABELS unit runtime)
bpe_add_test(NAME test_runtime_lockstep
  SOURCES ${_rt_dir}/test_runtime_lockstep.cpp LIBS ${_rt_libs} LABELS unit runtime)
bpe_add_test(NAME test_runtime_late_sensing
  SOURCES ${_rt_dir}/test_runtime_late_sensing.cpp LIBS ${_rt_libs} LABELS unit runtime)
# EdgeHistory is internal to the agent node (runtime/src).
target_include_directories(test_runtime_late_sensing PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
bpe_add_test(NAME test_sim_convergence
  SOURCES ${_rt_dir}/test_sim_convergence.cpp LIBS ${_rt_libs} LABELS unit sim)
bpe_add_test(NAME test_sim_time_models
  SOURCES ${_rt_dir}/test_sim_time_models.cpp LIBS ${_rt_libs} LABELS unit sim)
bpe_add_test(NAME test_sim_determinism
  SOURCES ${_rt_dir}/test_sim_determinism.cpp LIBS ${_rt_libs} bpe::report LABELS unit sim)
bpe_add_test(NAME test_sim_cross_check
  SOURCES ${_rt_dir}/test_sim_cross_check.cpp LIBS ${_rt_libs} LABELS unit sim cross_check)
bpe_add_test(NAME test_runtime_faults
  SOURCES ${_rt_dir}/test_runtime_faults.cpp LIBS ${_rt_libs} LABELS unit runtime)
# The neighbour-sample inbox is internal to the nodes (runtime/src).
target_include_directories(test_runtime_faults PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
bpe_add_test(NAME test_report
  SOURCES ${_rt_dir}/test_report.cpp LIBS ${_rt_libs} bpe::report bpe::dashboard_page
          nlohmann_json::nlohmann_json
  LABELS unit report)
foreach(_t test_runtime_network_emulator test_runtime_validation test_runtime_bus
           test_runtime_lockstep test_runtime_late_sensing test_sim_convergence test_sim_time_models test_sim_determinism
           test_sim_cross_check test_report test_runtime_faults)
  target_compile_definitions(${_t} PRIVATE BPE_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
# bpe-launch's fault timeline and netns text (launcher/), and the real-time run clock with clock
# faults (dds/program.hpp).
bpe_add_test(NAME test_launcher_faults
  SOURCES ${_rt_dir}/test_launcher_faults.cpp LIBS bpe_launch_lib LABELS unit launcher)
bpe_add_test(NAME test_run_clock
  SOURCES ${_rt_dir}/test_run_clock.cpp LIBS bpe::dds LABELS unit runtime)
# Late neighbour data: ReplayHistory (runtime/src) and replay in an agent.
bpe_add_test(NAME test_runtime_replay
  SOURCES ${_rt_dir}/test_runtime_replay.cpp LIBS ${_rt_libs} LABELS unit runtime)
target_include_directories(test_runtime_replay PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
target_compile_definitions(test_runtime_replay PRIVATE BPE_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The Recorder as the monitor feeds it (late rows, missing ticks) and the monitor's reader QoS.
bpe_add_test(NAME test_recorder
  SOURCES ${_rt_dir}/test_recorder.cpp LIBS ${_rt_libs} bpe::dds LABELS unit runtime)
target_compile_definitions(test_recorder PRIVATE BPE_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
bpe_add_test(NAME test_process_core
  SOURCES ${_rt_dir}/test_process_core.cpp LIBS bpe::dds LABELS unit runtime)
# Online excitation health: windowed PE levels from bearings, the online BPE level, warnings.
bpe_add_test(NAME test_online_excitation
  SOURCES ${_rt_dir}/test_online_excitation.cpp LIBS ${_rt_libs} LABELS unit runtime)
target_compile_definitions(test_online_excitation PRIVATE BPE_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
