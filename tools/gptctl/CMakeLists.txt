add_executable(gptctl main.cpp monitor_panel.cpp)
target_link_libraries(gptctl PRIVATE gpt_dds gpt_panel CLI11::CLI11 gpt_warnings)
install(TARGETS gptctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
