granrheo_add_test(test_io unit SOURCES config_test.cpp trajectory_test.cpp LIBS granrheo::io)
granrheo_add_test(test_io_lammps unit SOURCES lammps_data_test.cpp LIBS granrheo::io)
granrheo_add_test(test_checkpoint unit SOURCES checkpoint_test.cpp LIBS granrheo::io)
granrheo_add_test(test_packing_file unit SOURCES packing_file_test.cpp LIBS granrheo::io)
