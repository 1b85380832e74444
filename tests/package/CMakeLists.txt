# The installed tree and the Debian package, used as someone outside the tree would:
#   package.install   cmake --install into a temporary prefix (fixture of the next two)
#   package.consumer  examples/consumer configured and built against that prefix alone
#                     (find_package(bpe) and pkg-config bpe-core), then run
#   package.deb       cpack's .deb unpacked with dpkg -x; its bpe-sim run on its scenario
#   package.half_configured_tree  ./bpe on a tree whose configure stopped half way
# They need every installed target built (./bpe test builds everything first).
set(_prefix ${CMAKE_CURRENT_BINARY_DIR}/prefix)
add_test(NAME package.install
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install.sh ${PROJECT_BINARY_DIR} ${_prefix})
add_test(NAME package.consumer
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer.sh ${PROJECT_SOURCE_DIR}/examples/consumer
                 ${_prefix} ${CMAKE_CURRENT_BINARY_DIR}/consumer)
add_test(NAME package.deb
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deb.sh ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/deb ${PROJECT_VERSION})
set_tests_properties(package.install PROPERTIES FIXTURES_SETUP bpe_installed LABELS unit-package)
set_tests_properties(package.consumer PROPERTIES FIXTURES_REQUIRED bpe_installed
                     LABELS unit-package)
# cpack installs the same tree into its own staging folder: not run beside package.install.
set_tests_properties(package.deb PROPERTIES LABELS unit-package RESOURCE_LOCK bpe_install_tree
                     SKIP_RETURN_CODE 77)
set_tests_properties(package.install PROPERTIES RESOURCE_LOCK bpe_install_tree)
# ./bpe on a build tree whose configure stopped half way: configured again (a copy of the tree).
add_test(NAME package.half_configured_tree
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/half_configured.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(package.half_configured_tree PROPERTIES LABELS unit-package)
