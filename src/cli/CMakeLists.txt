add_library(granrheo_cli STATIC setup.cpp run_command.cpp model_command.cpp fit_command.cpp
                                plot_command.cpp export_command.cpp prepare_command.cpp compress_command.cpp
                                signals.cpp child_process.cpp sweep_command.cpp mpi_farm.cpp)
add_library(granrheo::cli ALIAS granrheo_cli)
target_link_libraries(granrheo_cli PUBLIC granrheo::io granrheo::protocol granrheo::sweep PRIVATE fmt::fmt OpenMP::OpenMP_CXX)
target_compile_definitions(granrheo_cli PRIVATE GRANRHEO_VERSION="${PROJECT_VERSION}")
# `granrheo plot` falls back on the source tree's scripts/ when none sits next to the build tree.
target_compile_definitions(granrheo_cli PRIVATE GRANRHEO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(granrheo main.cpp)
target_link_libraries(granrheo PRIVATE granrheo::cli CLI11::CLI11 granrheo_warnings)
target_compile_definitions(granrheo PRIVATE GRANRHEO_VERSION="${PROJECT_VERSION}")

# MPI is optional: with it, `mpirun -np R granrheo sweep` farms the points out over the ranks
# (cli/mpi_farm.cpp); without it, sweeps run on local processes and refuse an MPI launcher.
# The C API from C++, without the deprecated C++ bindings (libmpi_cxx).
set(MPI_CXX_SKIP_MPICXX ON)
if(GRANRHEO_WITH_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
endif()
if(GRANRHEO_WITH_MPI AND MPI_CXX_FOUND)
  message(STATUS "MPI ${MPI_CXX_VERSION} found: granrheo sweep runs under mpirun")
  target_link_libraries(granrheo_cli PRIVATE MPI::MPI_CXX)
  target_compile_definitions(granrheo_cli PRIVATE GRANRHEO_HAVE_MPI)
  set(GRANRHEO_HAVE_MPI ON CACHE INTERNAL "granrheo is built with MPI")
else()
  message(STATUS "MPI not found (libopenmpi-dev) or GRANRHEO_WITH_MPI=OFF: granrheo sweep runs on "
                 "local processes only")
  set(GRANRHEO_HAVE_MPI OFF CACHE INTERNAL "granrheo is built with MPI")
endif()
