# The stationary microcontroller: the framed protocol (COBS, CRC-16/CCITT,
# handshake, messages; pure) and the "mcu" device component.
add_library(gpt_mcu_protocol STATIC src/protocol.cpp)
target_include_directories(gpt_mcu_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gpt_mcu_protocol PRIVATE gpt_warnings)

add_library(gpt_driver_mcu STATIC src/mcu_device.cpp)
target_include_directories(gpt_driver_mcu PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gpt_driver_mcu PUBLIC gpt_mcu_protocol gpt_backend gpt_serial gpt_yamlcheck PRIVATE gpt_rt gpt_warnings)
