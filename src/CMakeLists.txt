# The engine, bottom up; a library only links the layers below it.
add_library(granrheo_core INTERFACE)
add_library(granrheo::core ALIAS granrheo_core)
target_include_directories(granrheo_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(granrheo_core INTERFACE granrheo_warnings OpenMP::OpenMP_CXX)

add_library(granrheo_space INTERFACE)
add_library(granrheo::space ALIAS granrheo_space)
target_link_libraries(granrheo_space INTERFACE granrheo::core)

add_library(granrheo_contact INTERFACE)
add_library(granrheo::contact ALIAS granrheo_contact)
target_link_libraries(granrheo_contact INTERFACE granrheo::core)

add_library(granrheo_neighbor INTERFACE)
add_library(granrheo::neighbor ALIAS granrheo_neighbor)
target_link_libraries(granrheo_neighbor INTERFACE granrheo::space OpenMP::OpenMP_CXX)

# Header-only but for the integrator's stability analysis (stability.cpp, Eigen for the 3x3
# eigenvalues of its step map).
add_library(granrheo_integrate STATIC integrate/stability.cpp)
add_library(granrheo::integrate ALIAS granrheo_integrate)
target_link_libraries(granrheo_integrate PUBLIC granrheo::neighbor granrheo::contact
                                         PRIVATE granrheo_eigen)

add_library(granrheo_observe INTERFACE)
add_library(granrheo::observe ALIAS granrheo_observe)
target_link_libraries(granrheo_observe INTERFACE granrheo::integrate)

add_subdirectory(analysis)
add_subdirectory(io)
add_subdirectory(sweep)
add_subdirectory(protocol)
add_subdirectory(cli)
