cmake_minimum_required(VERSION 3.25)
project(granrheo VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(GRANRHEO_WERROR "Treat compiler warnings as errors" OFF)
option(GRANRHEO_NATIVE "Optimise for the build machine (-march=native)" ON)
option(GRANRHEO_BUILD_TESTS "Build the GoogleTest suites" ON)
option(GRANRHEO_BUILD_BENCH "Build the Google Benchmark targets" ON)
option(GRANRHEO_BUILD_INTEGRATION "Build the sweep integration tests (tests/integration)" ON)
option(GRANRHEO_WITH_MPI "Build granrheo sweep's MPI task farm where CMake finds MPI" ON)

find_package(OpenMP REQUIRED)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)

# Every granrheo target gets the same warning set; CI adds -Werror.
add_library(granrheo_warnings INTERFACE)
target_compile_options(granrheo_warnings INTERFACE -Wall -Wextra -Wpedantic
                       $<$<BOOL:${GRANRHEO_WERROR}>:-Werror>)
if(GRANRHEO_NATIVE)
  target_compile_options(granrheo_warnings INTERFACE -march=native)
endif()
# Eigen, for every target that uses it. GCC < 13 with AVX-512 (-march=native) reports false
# -Wmaybe-uninitialized inside its own avx512fintrin.h when Eigen's kernels inline (GCC bug
# 105593), and in the sanitizer builds a false -Wuninitialized too, which -Werror turns into a
# failed build; -Wuninitialized stays on outside the sanitizer builds.
set(eigen_false_positives -Wno-maybe-uninitialized)
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=")
  list(APPEND eigen_false_positives -Wno-uninitialized)
endif()
add_library(granrheo_eigen INTERFACE)
target_link_libraries(granrheo_eigen INTERFACE Eigen3::Eigen)
target_compile_options(
  granrheo_eigen
  INTERFACE
    "$<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:${eigen_false_positives}>")
# sqrt without the errno branch: the pair loop never takes the root of a negative number, and
# the branch would keep the loop from being branch-free.
target_compile_options(granrheo_warnings INTERFACE -fno-math-errno)

add_subdirectory(src)

if(GRANRHEO_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(GRANRHEO_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# libFuzzer targets for the input readers (clang; see fuzz/CMakeLists.txt and the "fuzz" preset).
option(GRANRHEO_FUZZ "Build the libFuzzer targets in fuzz/" OFF)
if(GRANRHEO_FUZZ)
  add_subdirectory(fuzz)
endif()
