# bpe::suite and bpe-suite: suites of scenarios x seeds x fault cases, run in process
# (bpe::simulate on a thread pool) or one process per vehicle (bpe-launch), each run judged
# against its case's expectations; reports in JSON, Markdown and HTML with gnuplot SVG plots.
add_library(bpe_suite STATIC
  src/parse.cpp
  src/runs.cpp
  src/expect.cpp
  src/runner.cpp
  src/outputs.cpp
  src/plots.cpp
  src/workers.cpp
)
add_library(bpe::suite ALIAS bpe_suite)
target_include_directories(bpe_suite PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bpe_suite PUBLIC bpe::runtime bpe::scenario yaml-cpp
                      PRIVATE bpe::report bpe::dashboard_page nlohmann_json::nlohmann_json
                              Threads::Threads bpe::warnings)
target_compile_features(bpe_suite PUBLIC cxx_std_20)

add_executable(bpe-suite main.cpp)
target_link_libraries(bpe-suite PRIVATE bpe::suite CLI11::CLI11 bpe::warnings)

bpe_install_programs(bpe-suite)
