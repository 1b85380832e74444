# bpe::record: the recording format (SQLite, docs/recording.md), its reader, `bag info` and the
# in-process replay. bpe-record: the recorder process. bpe-bag: bag info, replay and compare.
find_package(SQLite3 REQUIRED)

add_library(bpe_record STATIC src/bag.cpp src/codec.cpp src/replay.cpp src/compare.cpp src/play.cpp)
add_library(bpe::record ALIAS bpe_record)
target_include_directories(bpe_record PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bpe_record
  PUBLIC bpe::dds bpe::runtime bpe::scenario bpe::report
  PRIVATE SQLite::SQLite3 yaml-cpp nlohmann_json::nlohmann_json bpe::warnings)

add_executable(bpe-record main.cpp)
target_link_libraries(bpe-record PRIVATE bpe::record bpe::dds bpe::warnings)

add_executable(bpe-bag bag_main.cpp)
target_link_libraries(bpe-bag PRIVATE bpe::record CLI11::CLI11 bpe::warnings)

# Installed: the recorder (started by bpe-launch) and bpe-bag (bag info / play, replay, compare).
bpe_install_programs(bpe-record bpe-bag)
