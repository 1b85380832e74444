# bpe-monitor: records a distributed run (runtime Recorder, bpe::report files, network.json).
add_executable(bpe-monitor main.cpp monitor_report.cpp)
target_link_libraries(bpe-monitor PRIVATE bpe::dds bpe::runtime nlohmann_json::nlohmann_json
                      bpe::warnings)
if(TARGET bpe::report)
  target_link_libraries(bpe-monitor PRIVATE bpe::report)
  target_compile_definitions(bpe-monitor PRIVATE BPE_HAVE_REPORT=1)
endif()
