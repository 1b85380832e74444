# tests of the recording (record/): the sample codec, the SQLite format (writer, reader, a writer
# killed mid-batch, truncated and corrupt files) and `compare`.
bpe_add_test(NAME test_record_bag
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_record_bag.cpp LIBS bpe::record LABELS unit record)
