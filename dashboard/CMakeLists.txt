# bpe::dashboard_page: the formation page (web/) with its data (RunStore), as formation.html or
# served live; bpe::dashboard_server: the live server (cpp-httplib, Server-Sent Events). The
# page's scripts are Debian's, found here and built into the program (src/assets.cpp).
find_file(BPE_CHART_JS NAMES chart.umd.js chart.min.js Chart.min.js Chart.js
          PATHS /usr/share/javascript/chart.js NO_DEFAULT_PATH)
find_file(BPE_THREE_JS NAMES three.min.js three.js PATHS /usr/share/javascript/three NO_DEFAULT_PATH)
if(NOT BPE_CHART_JS OR NOT BPE_THREE_JS)
  message(FATAL_ERROR "the formation page needs Debian's libjs-chart.js and libjs-three "
                      "(apt-get install libjs-chart.js libjs-three; ./bpe installs them)")
endif()
set(_page ${CMAKE_CURRENT_SOURCE_DIR}/web/formation.html)
set(_script ${CMAKE_CURRENT_SOURCE_DIR}/web/formation.js)
add_library(bpe_dashboard_page STATIC src/page.cpp src/assets.cpp)
add_library(bpe::dashboard_page ALIAS bpe_dashboard_page)
set_source_files_properties(src/assets.cpp PROPERTIES
  OBJECT_DEPENDS "${_page};${_script};${BPE_CHART_JS};${BPE_THREE_JS}"
  COMPILE_DEFINITIONS "BPE_ASSET_PAGE=${_page};BPE_ASSET_SCRIPT=${_script};BPE_ASSET_CHART=${BPE_CHART_JS};BPE_ASSET_THREE=${BPE_THREE_JS}")
target_include_directories(bpe_dashboard_page PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bpe_dashboard_page PUBLIC bpe::runtime nlohmann_json::nlohmann_json
                      PRIVATE bpe::warnings)
target_compile_features(bpe_dashboard_page PUBLIC cxx_std_20)

find_path(BPE_HTTPLIB_INCLUDE httplib.h)
find_library(BPE_HTTPLIB_LIBRARY cpp-httplib)  # Debian builds cpp-httplib as a shared library
if(NOT BPE_HTTPLIB_INCLUDE OR NOT BPE_HTTPLIB_LIBRARY)
  message(FATAL_ERROR "bpe-monitor --dashboard needs cpp-httplib (apt-get install libcpp-httplib-dev)")
endif()
add_library(bpe_dashboard_server STATIC src/server.cpp)
add_library(bpe::dashboard_server ALIAS bpe_dashboard_server)
target_include_directories(bpe_dashboard_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${BPE_HTTPLIB_INCLUDE})
target_link_libraries(bpe_dashboard_server PUBLIC bpe::dashboard_page PRIVATE ${BPE_HTTPLIB_LIBRARY} Threads::Threads
                      bpe::warnings)

# Installed: bpe::dashboard_page (bpe::report links it) and its headers.
bpe_install_library(TARGET bpe_dashboard_page EXPORT_NAME dashboard_page)
bpe_install_headers(${CMAKE_CURRENT_SOURCE_DIR}/include)
