# gpt-plant: the virtual plant in real time behind the rig's wire protocols
# on pseudo-terminals (hardware-in-the-loop without the hardware).
add_library(gpt_emulator STATIC src/links.cpp src/can_link.cpp)
target_include_directories(gpt_emulator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gpt_emulator PUBLIC gpt_serial gpt_xbee_codec gpt_mcu_protocol gpt_canopen gpt_backend PRIVATE gpt_warnings)

add_executable(gpt-plant main.cpp)
target_link_libraries(gpt-plant PRIVATE gpt_emulator gpt_plant gpt_rt gpt_yamlcheck CLI11::CLI11 gpt_warnings)
install(TARGETS gpt-plant RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
