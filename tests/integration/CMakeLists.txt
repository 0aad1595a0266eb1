# Sweeps driven by the engines users run them with: Snakemake, a Slurm job array, mpirun. Each is
# a script that runs a small sweep for real and compares its tables with the local pool's;
# label "integration" (CI runs them; a script exits 77, "skipped", when its engine is missing
# and says why).
function(granrheo_add_script_test name script)
  add_test(NAME ${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script} $<TARGET_FILE:granrheo>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/${name})
  set_tests_properties(${name} PROPERTIES LABELS integration SKIP_RETURN_CODE 77
                       ENVIRONMENT OMP_WAIT_POLICY=passive ${ARGN})
endfunction()

add_executable(test_sweep_cli sweep_cli_test.cpp)
target_link_libraries(test_sweep_cli PRIVATE GTest::gtest GTest::gtest_main granrheo_warnings)
target_compile_definitions(test_sweep_cli PRIVATE GRANRHEO_BINARY="$<TARGET_FILE:granrheo>"
                           GRANRHEO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           GRANRHEO_MPIEXEC="$<$<BOOL:${GRANRHEO_HAVE_MPI}>:${MPIEXEC_EXECUTABLE}>")
add_dependencies(test_sweep_cli granrheo)
gtest_discover_tests(test_sweep_cli PROPERTIES LABELS integration ENVIRONMENT
                     OMP_WAIT_POLICY=passive DISCOVERY_TIMEOUT 60)

granrheo_add_script_test(snakemake_test snakemake_test.sh)
# Starts a private one-node Slurm cluster (its own munged, slurmctld and slurmd on free ports),
# killed when it ends. Serial: the node is this host, and a second cluster beside it would
# share its cores.
granrheo_add_script_test(slurm_test slurm_test.sh)
set_tests_properties(slurm_test PROPERTIES RUN_SERIAL TRUE TIMEOUT 900)
