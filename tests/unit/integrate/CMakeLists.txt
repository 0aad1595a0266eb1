granrheo_add_test(test_integrate unit
  SOURCES contact_forces_test.cpp sllod_order_test.cpp reference_run_test.cpp stability_test.cpp
    frictional_stability_test.cpp
  # Eigen: the stability test's dense eigensolver oracle.
  LIBS granrheo::protocol Eigen3::Eigen)
# GCC < 13 with AVX-512 reports false -Wmaybe-uninitialized, and under the sanitizers (asan
# preset) -Wuninitialized, inside avx512fintrin.h when Eigen's kernels inline (GCC bug 105593;
# see src/analysis/CMakeLists.txt).
target_compile_options(
  test_integrate
  PRIVATE
  "$<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-maybe-uninitialized;-Wno-uninitialized>")
