add_library(gpt_yamlcheck STATIC src/reader.cpp src/emit.cpp)
target_include_directories(gpt_yamlcheck PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gpt_yamlcheck PUBLIC yaml-cpp PRIVATE gpt_warnings)
