granrheo_add_test(test_sweep unit SOURCES sweep_file_test.cpp results_test.cpp
                  LIBS granrheo::sweep)
