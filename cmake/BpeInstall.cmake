# What the folders' install rules share (included by the top CMakeLists.txt before the folders).
#
# Layout under the prefix (GNUInstallDirs):
#   bin/                      bpe (the command), bpe-sim, bpe-launch, bpe-suite, bpe-world, ...
#   lib/libbpe_*.a            the libraries (static; see docs/library.md)
#   lib/cmake/bpe/            the CMake package: find_package(bpe CONFIG) -> bpe::core, ...
#   lib/pkgconfig/bpe-core.pc
#   include/bpe/...           public headers (with the generated version.hpp and IDL types)
#   share/bpe/scenarios/      shipped scenarios; share/bpe/suites/ the suites
#   share/bpe/cyclonedds/     Cyclone DDS configurations; share/bpe/security/ the credentials script
#   share/doc/bpe/            README and docs
#   share/bash-completion/completions/bpe
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The export set of bpe::core and its (empty) warning target: Eigen only.
set(BPE_CORE_EXPORT bpeCoreTargets)
# The export set of every other library (yaml-cpp, spdlog, nlohmann_json, CLI11, Cyclone DDS).
set(BPE_EXPORT bpeTargets)

# bpe_install_library(TARGET tgt EXPORT_NAME name [CORE]): installs a library of the tree into
# the export set under bpe::<name>. Its include folders inside the source or build tree become
# build-only and the installed include/ folder (or include/<INCLUDE_SUBDIR>) takes their place, so
# the folders' own target_include_directories lines stay as they are.
function(bpe_install_library)
  cmake_parse_arguments(L "CORE" "TARGET;EXPORT_NAME;INCLUDE_SUBDIR" "" ${ARGN})
  set_target_properties(${L_TARGET} PROPERTIES EXPORT_NAME ${L_EXPORT_NAME})
  set(_inc ${CMAKE_INSTALL_INCLUDEDIR})
  if(L_INCLUDE_SUBDIR)
    set(_inc ${CMAKE_INSTALL_INCLUDEDIR}/${L_INCLUDE_SUBDIR})
  endif()
  foreach(_prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
    get_target_property(_dirs ${L_TARGET} ${_prop})
    if(NOT _dirs)
      continue()
    endif()
    set(_new "")
    set(_in_tree FALSE)
    foreach(_d IN LISTS _dirs)
      string(FIND "${_d}" "${PROJECT_SOURCE_DIR}/" _s)
      string(FIND "${_d}" "${PROJECT_BINARY_DIR}/" _b)
      if(_s EQUAL 0 OR _b EQUAL 0)
        list(APPEND _new "$<BUILD_INTERFACE:${_d}>")
        set(_in_tree TRUE)
      else()
        list(APPEND _new "${_d}")
      endif()
    endforeach()
    if(_in_tree)
      list(APPEND _new "$<INSTALL_INTERFACE:${_inc}>")
    endif()
    set_target_properties(${L_TARGET} PROPERTIES ${_prop} "${_new}")
  endforeach()
  set(_export ${BPE_EXPORT})
  if(L_CORE)
    set(_export ${BPE_CORE_EXPORT})
  endif()
  install(TARGETS ${L_TARGET} EXPORT ${_export}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

# bpe_install_programs(tgt...): the programs, into bin/.
function(bpe_install_programs)
  install(TARGETS ${ARGN} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT bin)
endfunction()

# bpe_install_headers(DIR): a folder's include/ tree (include/bpe/<folder>/*.hpp).
function(bpe_install_headers dir)
  install(DIRECTORY ${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev
          FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
endfunction()
