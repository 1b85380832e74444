# bpe::dds: the Cyclone DDS implementation of bpe::Bus (RAII wrappers, QoS, message conversion)
# and what the distributed-runtime programs share (command line, network check, logging).
add_library(bpe_dds STATIC
  src/error.cpp
  src/entity.cpp
  src/qos.cpp
  src/convert.cpp
  src/dds_bus.cpp
  src/program.cpp
  src/security.cpp
  src/vehicle.cpp
)
add_library(bpe::dds ALIAS bpe_dds)
target_include_directories(bpe_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bpe_dds
  PUBLIC bpe::idl bpe::runtime bpe::scenario CycloneDDS::ddsc CLI11::CLI11 spdlog::spdlog
  PRIVATE bpe::warnings ${CMAKE_DL_LIBS})
target_compile_features(bpe_dds PUBLIC cxx_std_20)
