add_library(granrheo_protocol STATIC preparation.cpp fire_linear.cpp fire_hertz.cpp run_driver.cpp duties.cpp ensemble.cpp
                              compression.cpp)
add_library(granrheo::protocol ALIAS granrheo_protocol)
target_link_libraries(granrheo_protocol PUBLIC granrheo::observe PRIVATE fmt::fmt)
