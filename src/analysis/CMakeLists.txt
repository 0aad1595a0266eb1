# Pure math on stress/strain time series: harmonic analysis, phase binning, constitutive models
# and their fits. No files, no engine.
add_library(granrheo_analysis STATIC series.cpp fit.cpp oscillatory.cpp lissajous.cpp models.cpp
                                     model_fit.cpp block_average.cpp flow_curve.cpp)
add_library(granrheo::analysis ALIAS granrheo_analysis)
target_include_directories(granrheo_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
# PUBLIC: the Eigen types in fit.hpp carry Eigen's kernels to the users of this library.
target_link_libraries(granrheo_analysis PUBLIC granrheo_warnings granrheo_eigen)
