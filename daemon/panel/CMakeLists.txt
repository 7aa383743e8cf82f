# The live status panel shared by gptd --status and gptctl monitor: pure
# rendering (panel.cpp) and the terminal writer (live_panel.cpp).
add_library(gpt_panel STATIC src/panel.cpp src/live_panel.cpp)
target_include_directories(gpt_panel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gpt_panel PRIVATE gpt_core gpt_warnings)
add_library(gpt::panel ALIAS gpt_panel)
