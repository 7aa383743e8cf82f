# The backend interface (the port between the control core and every backend).
add_library(gpt_backend STATIC src/backend.cpp)
target_include_directories(gpt_backend PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gpt_backend PRIVATE gpt_warnings)
add_library(gpt::backend ALIAS gpt_backend)
