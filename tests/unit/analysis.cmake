# tests of the analysis area: graph, geometry, excitation, trajectories, integrator, RNG and noise
bpe_add_test(NAME test_graph SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_graph.cpp
             LIBS bpe::core LABELS unit analysis)
bpe_add_test(NAME test_geometry SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_geometry.cpp
             LIBS bpe::core LABELS unit analysis)
bpe_add_test(NAME test_excitation SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_excitation.cpp
             LIBS bpe::core LABELS unit analysis)
bpe_add_test(NAME test_trajectory SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_trajectory.cpp
             LIBS bpe::core LABELS unit analysis)
bpe_add_test(NAME test_integrator SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_integrator.cpp
             LIBS bpe::core LABELS unit analysis)
bpe_add_test(NAME test_random_noise SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_random_noise.cpp
             LIBS bpe::core LABELS unit analysis)
