add_library(gpt_config STATIC src/config.cpp)
target_include_directories(gpt_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gpt_config PUBLIC gpt_core gpt_yamlcheck PRIVATE gpt_warnings)
