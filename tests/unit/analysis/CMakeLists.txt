granrheo_add_test(test_analysis unit
  SOURCES test_oscillatory.cpp test_lissajous.cpp test_fit.cpp test_models.cpp test_model_fit.cpp
          test_block_average.cpp test_flow_curve.cpp
  LIBS granrheo::analysis)
