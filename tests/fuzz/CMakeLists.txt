# The fuzz harness: mutated samples of every topic through the conversion code of the DDS bus,
# the boundary validator and the nodes, in process (no DDS participant). Label `unit-fuzz`: part
# of the unit suite (`ctest -LE integration`) and of the sanitizer pass of .ci/run.
bpe_add_test(NAME test_fuzz_samples SOURCES fuzz_samples.cpp
             LIBS bpe::dds bpe::runtime bpe::scenario LABELS unit fuzz)
