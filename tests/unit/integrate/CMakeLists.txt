granrheo_add_test(test_integrate unit
  SOURCES contact_forces_test.cpp sllod_order_test.cpp reference_run_test.cpp stability_test.cpp
    frictional_stability_test.cpp
  # Eigen: the stability test's dense eigensolver oracle.
  LIBS granrheo::protocol granrheo_eigen)
