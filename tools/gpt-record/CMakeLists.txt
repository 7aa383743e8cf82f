add_executable(gpt-record main.cpp)
target_link_libraries(gpt-record PRIVATE gpt_dds gpt_recording CLI11::CLI11 gpt_warnings)
install(TARGETS gpt-record RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
