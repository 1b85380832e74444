# bpe::dds: the Cyclone DDS implementation of bpe::Bus (RAII wrappers, QoS, message conversion)
# and what the distributed-runtime programs share (command line, network check, logging).
# bpe::fingerprint: the run fingerprint (scenario only, no DDS: bpe-launch links it too).
add_library(bpe_fingerprint STATIC src/fingerprint.cpp)
add_library(bpe::fingerprint ALIAS bpe_fingerprint)
target_include_directories(bpe_fingerprint PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bpe_fingerprint PUBLIC bpe::scenario PRIVATE bpe::warnings)

add_library(bpe_dds STATIC
  src/error.cpp
  src/entity.cpp
  src/qos.cpp
  src/convert.cpp
  src/dds_bus.cpp
  src/program.cpp
  src/security.cpp
  src/vehicle.cpp
  src/process.cpp
)
add_library(bpe::dds ALIAS bpe_dds)
target_include_directories(bpe_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bpe_dds
  PUBLIC bpe::idl bpe::fingerprint bpe::runtime bpe::scenario CycloneDDS::ddsc CLI11::CLI11
         spdlog::spdlog
  PRIVATE bpe::warnings ${CMAKE_DL_LIBS})
target_compile_features(bpe_dds PUBLIC cxx_std_20)

# Installed: bpe::dds, bpe::fingerprint and their headers.
bpe_install_library(TARGET bpe_fingerprint EXPORT_NAME fingerprint)
bpe_install_library(TARGET bpe_dds EXPORT_NAME dds)
bpe_install_headers(${CMAKE_CURRENT_SOURCE_DIR}/include)
