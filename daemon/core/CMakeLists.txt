# The control core: a pure library (no I/O, no clocks, no allocation per step).
file(GLOB GPT_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(gpt_core STATIC ${GPT_CORE_SOURCES})
target_include_directories(gpt_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gpt_core PUBLIC gpt_backend PRIVATE gpt_warnings)
