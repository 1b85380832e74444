# bpe::report: timeseries.csv, summary.json and gnuplot plots of a run. Depends on bpe::runtime
# and nlohmann_json; plots are made by running gnuplot (pngcairo) as a separate process.
add_library(bpe_report STATIC
  src/report.cpp
)
add_library(bpe::report ALIAS bpe_report)
target_include_directories(bpe_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bpe_report PUBLIC bpe::runtime PRIVATE nlohmann_json::nlohmann_json bpe::dashboard_page bpe::warnings)
target_compile_features(bpe_report PUBLIC cxx_std_20)

# Installed: bpe::report and its headers.
bpe_install_library(TARGET bpe_report EXPORT_NAME report)
bpe_install_headers(${CMAKE_CURRENT_SOURCE_DIR}/include)
