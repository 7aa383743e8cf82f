# Benchmarks (ctest label: bench; run with `ctest -L bench`). Each area owns a subfolder.
foreach(d core plant daemon dds runner)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
