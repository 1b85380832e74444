# The installed package (included at the end of the top CMakeLists.txt, after every folder):
# the exported CMake targets, bpeConfig.cmake and its version file, bpe-core.pc, the data and
# documents, the `bpe` command with its bash completion, and CPack's Debian package.

set(BPE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/bpe)
install(EXPORT ${BPE_CORE_EXPORT} NAMESPACE bpe:: DESTINATION ${BPE_CMAKE_DIR} COMPONENT dev)
install(EXPORT ${BPE_EXPORT} NAMESPACE bpe:: DESTINATION ${BPE_CMAKE_DIR} COMPONENT dev)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/bpeConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/cmake/bpeConfig.cmake
                              INSTALL_DESTINATION ${BPE_CMAKE_DIR}
                              PATH_VARS CMAKE_INSTALL_DATADIR)
# 0.x: a minor version may break the API, so only the same major.minor is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cmake/bpeConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cmake/bpeConfig.cmake
              ${PROJECT_BINARY_DIR}/cmake/bpeConfigVersion.cmake
        DESTINATION ${BPE_CMAKE_DIR} COMPONENT dev)

# pkg-config: relocatable (the prefix is found from the .pc file's own folder), so that
# `cmake --install --prefix DIR` and an unpacked .deb both give the right paths.
file(RELATIVE_PATH BPE_PC_TO_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" BPE_PC_TO_PREFIX "${BPE_PC_TO_PREFIX}")
configure_file(${PROJECT_SOURCE_DIR}/cmake/bpe-core.pc.in ${PROJECT_BINARY_DIR}/cmake/bpe-core.pc
               @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/cmake/bpe-core.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT dev)

# Data: scenarios (with generate.py), suites, Cyclone DDS configurations, the credentials script.
set(BPE_SHARE ${CMAKE_INSTALL_DATADIR}/bpe)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenarios/ DESTINATION ${BPE_SHARE}/scenarios COMPONENT bin
        PATTERN "__pycache__" EXCLUDE)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/suites/ DESTINATION ${BPE_SHARE}/suites COMPONENT bin)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/deploy/cyclonedds/ DESTINATION ${BPE_SHARE}/cyclonedds
        COMPONENT bin)
install(PROGRAMS ${PROJECT_SOURCE_DIR}/deploy/security/make-credentials.sh
        DESTINATION ${BPE_SHARE}/security COMPONENT bin)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT bin)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT bin)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples
        COMPONENT dev PATTERN "build" EXCLUDE PATTERN "__pycache__" EXCLUDE)

# The command: the same script as ./bpe, which runs the installed programs when it finds no
# source tree beside it; and its bash completion.
install(PROGRAMS ${PROJECT_SOURCE_DIR}/bpe DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT bin)
install(FILES ${PROJECT_SOURCE_DIR}/cmake/bpe-completion.bash
        DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions RENAME bpe COMPONENT bin)

# CPack: build/release/bpe_<version>_amd64.deb (./bpe package). The programs link the shared
# libraries of these Debian packages; the -dev ones are what find_package(bpe) needs.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME bpe)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "bpe")
set(CPACK_PACKAGE_CONTACT "bpe maintainers <bpe@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "bearing-only formation observers and controller, one process per vehicle over Cyclone DDS")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # bpe_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_DEPENDS
    "libyaml-cpp0.7, libspdlog1.10, libfmt9, cyclonedds-tools, libddsc0debian, libsqlite3-0, \
libcpp-httplib0.11, gnuplot-nox, bash, python3")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS
    "libeigen3-dev, libyaml-cpp-dev, libspdlog-dev, libcli11-dev, nlohmann-json3-dev, \
cyclonedds-dev, cmake, pkg-config, python3-numpy, openssl, iproute2, nftables")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "python3-matplotlib, python3-pytest, bash-completion")
set(CPACK_OUTPUT_FILE_PREFIX ${PROJECT_BINARY_DIR})
set(CPACK_STRIP_FILES ON)
include(CPack)
