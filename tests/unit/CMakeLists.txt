# Mirrors src/: one folder per layer.
foreach(layer core space contact neighbor integrate observe protocol analysis io sweep cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt)
    add_subdirectory(${layer})
  endif()
endforeach()
