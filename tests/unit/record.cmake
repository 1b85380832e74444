# tests of the recording (record/): the sample codec, the SQLite format (writer, reader, a writer
# killed mid-batch, truncated and corrupt files) and `compare`.
bpe_add_test(NAME test_record_bag
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_record_bag.cpp LIBS bpe::record LABELS unit record)
# The replay of a real-time recording with the run's timing, against an in-process real-time run
# with random arrivals and overruns (no DDS).
bpe_add_test(NAME test_record_replay_timing
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_record_replay_timing.cpp LIBS bpe::record
  LABELS unit record)
target_compile_definitions(test_record_replay_timing PRIVATE
                           BPE_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
