# bpe-monitor: records a distributed run (runtime Recorder, bpe::report files, network.json).
add_executable(bpe-monitor main.cpp monitor_report.cpp)
target_link_libraries(bpe-monitor PRIVATE bpe::dds bpe::runtime bpe::report bpe::dashboard_server
                      nlohmann_json::nlohmann_json spdlog::spdlog bpe::warnings)

bpe_install_programs(bpe-monitor)
