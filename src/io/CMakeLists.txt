add_library(granrheo_io STATIC config.cpp summary.cpp timeseries.cpp rheology_report.cpp run_directory.cpp
                               timeseries_reader.cpp trajectory.cpp lammps_data.cpp
                               checkpoint.cpp durable_file.cpp packing_file.cpp)
add_library(granrheo::io ALIAS granrheo_io)
target_include_directories(granrheo_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(granrheo_io
  PUBLIC granrheo_warnings granrheo::protocol granrheo::analysis nlohmann_json::nlohmann_json
  PRIVATE tomlplusplus::tomlplusplus fmt::fmt)
target_compile_definitions(granrheo_io PRIVATE GRANRHEO_VERSION="${PROJECT_VERSION}")
