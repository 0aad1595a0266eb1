# libFuzzer targets (GRANRHEO_FUZZ=ON, clang only; the "fuzz" preset). The preset compiles the
# whole project with -fsanitize=fuzzer-no-link,address,undefined so that the libraries under test
# carry coverage instrumentation and sanitizer checks; each fuzzer links libFuzzer's main.
# fuzz/run.sh runs every fuzz_* executable built here over its seed corpus fuzz/corpus/<name>/.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "GRANRHEO_FUZZ needs clang (libFuzzer); use the \"fuzz\" preset")
endif()
if(NOT CMAKE_CXX_FLAGS MATCHES "fuzzer-no-link")
  message(WARNING "CMAKE_CXX_FLAGS lacks -fsanitize=fuzzer-no-link: the libraries under test "
                  "carry no coverage instrumentation; use the \"fuzz\" preset")
endif()

# granrheo_add_fuzzer(NAME SOURCE LIBS...): the fuzzer fuzz_NAME from SOURCE, linked to LIBS;
# its seed corpus is fuzz/corpus/NAME/.
function(granrheo_add_fuzzer name source)
  add_executable(fuzz_${name} ${source})
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN} granrheo_warnings)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endfunction()

granrheo_add_fuzzer(config fuzz_config.cpp granrheo::io granrheo::cli)
granrheo_add_fuzzer(checkpoint fuzz_checkpoint.cpp granrheo::io)
granrheo_add_fuzzer(packing fuzz_packing.cpp granrheo::io)
