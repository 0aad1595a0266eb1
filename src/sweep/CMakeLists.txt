# The layer above single runs: a sweep file's points and the tables of their results. A run
# knows nothing of the sweep it is in; the cli runs each point as an ordinary `granrheo run`.
add_library(granrheo_sweep STATIC sweep_file.cpp results.cpp)
add_library(granrheo::sweep ALIAS granrheo_sweep)
target_include_directories(granrheo_sweep PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(granrheo_sweep
  PUBLIC granrheo_warnings granrheo::io nlohmann_json::nlohmann_json
  PRIVATE tomlplusplus::tomlplusplus fmt::fmt)
