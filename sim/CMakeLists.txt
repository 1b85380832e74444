# bpe-sim: the in-process simulator program (thin main over bpe::runtime and bpe::report).
add_executable(bpe-sim main.cpp)
target_link_libraries(bpe-sim PRIVATE bpe::runtime bpe::report bpe::scenario CLI11::CLI11 bpe::warnings)

bpe_install_programs(bpe-sim)
