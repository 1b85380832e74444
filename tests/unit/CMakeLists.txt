# Unit and property tests, one file per area, each owned by the area's .cmake list.
include(${CMAKE_CURRENT_SOURCE_DIR}/analysis.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/observers.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/scenario.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/runtime.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/suite.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/record.cmake)
