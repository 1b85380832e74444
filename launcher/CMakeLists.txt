# bpe-launch: starts and supervises every process of a distributed run (no DDS of its own).
add_executable(bpe-launch main.cpp)
target_link_libraries(bpe-launch PRIVATE bpe::scenario CLI11::CLI11 bpe::warnings)
target_compile_definitions(bpe-launch PRIVATE BPE_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}")
