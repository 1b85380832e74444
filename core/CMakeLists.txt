# bpe::core: the paper's mathematics. Depends on Eigen (and Spectra, header-only, inside
# excitation.cpp) only: no DDS, no logging, no I/O.
add_library(bpe_core STATIC
  src/graph.cpp
  src/geometry.cpp
  src/excitation.cpp
  src/trajectory.cpp
  src/random.cpp
  src/noise.cpp
  src/integrator.cpp
  src/edge_observer.cpp
  src/centralized_observer.cpp
  src/distributed_observer.cpp
)
add_library(bpe::core ALIAS bpe_core)
target_include_directories(bpe_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bpe_core PUBLIC Eigen3::Eigen PRIVATE bpe::warnings)
# Spectra (header-only, on Eigen): the sparse symmetric eigen-solver of bpe_level.
find_path(SPECTRA_INCLUDE_DIR Spectra/SymEigsSolver.h)
if(NOT SPECTRA_INCLUDE_DIR)
  message(FATAL_ERROR "Spectra not found (Spectra/SymEigsSolver.h): install Debian's libspectra-dev")
endif()
target_include_directories(bpe_core SYSTEM PRIVATE ${SPECTRA_INCLUDE_DIR})
target_compile_features(bpe_core PUBLIC cxx_std_20)
# Eigen's headers are third-party: include them as SYSTEM so our warnings stay ours.
get_target_property(_eigen_inc Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(bpe_core SYSTEM PUBLIC ${_eigen_inc})

# Installed: bpe::core (export set bpeCoreTargets: Eigen only) and its headers.
bpe_install_library(TARGET bpe_warnings EXPORT_NAME warnings CORE)
bpe_install_library(TARGET bpe_core EXPORT_NAME core CORE)
bpe_install_headers(${CMAKE_CURRENT_SOURCE_DIR}/include)
