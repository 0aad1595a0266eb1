add_library(granrheo_cli STATIC setup.cpp run_command.cpp model_command.cpp fit_command.cpp
                                plot_command.cpp export_command.cpp prepare_command.cpp
                                signals.cpp)
add_library(granrheo::cli ALIAS granrheo_cli)
target_link_libraries(granrheo_cli PUBLIC granrheo::io granrheo::protocol PRIVATE fmt::fmt OpenMP::OpenMP_CXX)
target_compile_definitions(granrheo_cli PRIVATE GRANRHEO_VERSION="${PROJECT_VERSION}")
# `granrheo plot` falls back on the source tree's scripts/ when none sits next to the build tree.
target_compile_definitions(granrheo_cli PRIVATE GRANRHEO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(granrheo main.cpp)
target_link_libraries(granrheo PRIVATE granrheo::cli CLI11::CLI11 granrheo_warnings)
target_compile_definitions(granrheo PRIVATE GRANRHEO_VERSION="${PROJECT_VERSION}")
