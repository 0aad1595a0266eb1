granrheo_add_test(test_physics physics
  SOURCES restitution_test.cpp hertz_test.cpp friction_test.cpp energy_test.cpp momentum_test.cpp lees_edwards_image_test.cpp
    crystal_test.cpp stability_test.cpp energy_balance_test.cpp compression_test.cpp
  LIBS granrheo::protocol)

# FIRE on 1000-grain packings: a separate executable so that it can be run on its own.
granrheo_add_test(test_jamming physics
  SOURCES jamming_test.cpp
  LIBS granrheo::protocol)

# Checkpoint and restart: interrupted and resumed runs are bit-identical to uninterrupted ones.
granrheo_add_test(test_restart physics
  SOURCES restart_test.cpp
  LIBS granrheo::io)
