granrheo_add_test(test_integrate unit
  SOURCES contact_forces_test.cpp sllod_order_test.cpp reference_run_test.cpp
  LIBS granrheo::protocol)
