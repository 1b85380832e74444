# bpe-launch: starts and supervises every process of a distributed run (no DDS of its own).
# bpe_launch_lib: its fault timeline, the netns substrate and process helpers (unit-tested).
add_library(bpe_launch_lib STATIC fault_timeline.cpp netns.cpp process.cpp)
target_include_directories(bpe_launch_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bpe_launch_lib PUBLIC bpe::scenario PRIVATE bpe::warnings)
add_executable(bpe-launch main.cpp)
target_link_libraries(bpe-launch PRIVATE bpe_launch_lib bpe::fingerprint CLI11::CLI11
                      nlohmann_json::nlohmann_json bpe::warnings)
target_compile_definitions(bpe-launch PRIVATE BPE_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}")

bpe_install_programs(bpe-launch)
