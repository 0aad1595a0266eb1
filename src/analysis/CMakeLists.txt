# Pure math on stress/strain time series: harmonic analysis, phase binning, constitutive models
# and their fits. No files, no engine.
add_library(granrheo_analysis STATIC series.cpp fit.cpp oscillatory.cpp lissajous.cpp models.cpp
                                     model_fit.cpp block_average.cpp flow_curve.cpp)
add_library(granrheo::analysis ALIAS granrheo_analysis)
target_include_directories(granrheo_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(granrheo_analysis PUBLIC granrheo_warnings Eigen3::Eigen)
# GCC < 13 with AVX-512 (-march=native) reports false -Wmaybe-uninitialized inside its own
# avx512fintrin.h when Eigen kernels inline (GCC bug 105593), and in the sanitizer builds a false
# -Wuninitialized too, which -Werror turns into a failed build. PUBLIC because the Eigen types in
# fit.hpp carry the same kernels to users. -Wuninitialized stays on outside the sanitizer builds.
set(eigen_false_positives -Wno-maybe-uninitialized)
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=")
  list(APPEND eigen_false_positives -Wno-uninitialized)
endif()
target_compile_options(
  granrheo_analysis
  PUBLIC
    "$<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:${eigen_false_positives}>")
