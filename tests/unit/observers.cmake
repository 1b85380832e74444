# tests of the observers area: lem:estimator_ij, thm:centralize, TH-dec, and the cross-check of the
# per-edge / per-agent classes against the dense stacked formulation (support/dense_reference.hpp).
bpe_add_test(NAME test_edge_observer
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_edge_observer.cpp
  LIBS bpe::core LABELS unit observers)
bpe_add_test(NAME test_centralized_observer
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_centralized_observer.cpp
  LIBS bpe::core LABELS unit observers)
bpe_add_test(NAME test_distributed_observer
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_distributed_observer.cpp
  LIBS bpe::core LABELS unit observers)
bpe_add_test(NAME test_cross_check
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_cross_check.cpp
  LIBS bpe::core LABELS unit observers cross_check)
