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
