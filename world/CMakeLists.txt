# bpe-world: the world process of a distributed run (runtime WorldNode over bpe::dds).
add_executable(bpe-world main.cpp)
target_link_libraries(bpe-world PRIVATE bpe::dds bpe::runtime bpe::warnings)

bpe_install_programs(bpe-world)
