include(GoogleTest)

# granrheo_add_test(NAME LABEL SOURCES... LIBS ...): one GoogleTest executable, its cases
# registered with ctest under LABEL ("unit", "physics" or the opt-in "validation").
function(granrheo_add_test name label)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main granrheo_warnings)
  # Passive OpenMP waiting: ctest runs tests side by side, and spinning threads of one test
  # would starve the other on a 2-core machine.
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} ENVIRONMENT OMP_WAIT_POLICY=passive
                       DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(unit)
add_subdirectory(physics)
if(GRANRHEO_BUILD_INTEGRATION)
  add_subdirectory(integration)
endif()
