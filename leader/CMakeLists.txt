# bpe-leader: the leader's vehicle; in centralized scenarios it also hosts the CentralEstimator.
add_executable(bpe-leader main.cpp)
target_link_libraries(bpe-leader PRIVATE bpe::dds bpe::runtime bpe::warnings)

bpe_install_programs(bpe-leader)
