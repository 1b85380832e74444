# bpe-agent: one vehicle of a distributed run (runtime AgentNode over bpe::dds).
add_executable(bpe-agent main.cpp)
target_link_libraries(bpe-agent PRIVATE bpe::dds bpe::runtime bpe::warnings)

bpe_install_programs(bpe-agent)
