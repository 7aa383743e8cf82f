# plant: the virtual plant. One library (model, walker, sensors, faults,
# scenarios, the VirtualPlant device component). The plant never includes gpt/core/* (controller) headers.
file(GLOB GPT_PLANT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(gpt_plant STATIC ${GPT_PLANT_SOURCES})
target_include_directories(gpt_plant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gpt_plant
  PUBLIC gpt_backend gpt_yamlcheck
  PRIVATE SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense
          Eigen3::Eigen gpt_warnings)
add_library(gpt::plant ALIAS gpt_plant)
# The fixed-size vector and solver loops (length 5) unrolled: no loop
# set-up left (floating-point semantics unchanged: no -ffast-math).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/fixed_size_ops.cpp PROPERTIES COMPILE_OPTIONS "-funroll-loops")
