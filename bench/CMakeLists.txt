# Microbenchmarks (Google Benchmark): the whole step and its parts at N = 4000.
add_executable(bench_engine bench_engine.cpp)
target_link_libraries(bench_engine PRIVATE granrheo::protocol benchmark::benchmark granrheo_warnings)

# Whole runs through the oscillatory driver, one system size per process (bench/scaling.sh).
add_executable(bench_scaling bench_scaling.cpp)
target_link_libraries(bench_scaling PRIVATE granrheo::protocol CLI11::CLI11
                      nlohmann_json::nlohmann_json fmt::fmt granrheo_warnings)
