# The wearable radio: XBee API frame codec and payload (pure), and the
# "xbee" device component.
add_library(gpt_xbee_codec STATIC src/codec.cpp)
target_include_directories(gpt_xbee_codec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gpt_xbee_codec PRIVATE gpt_warnings)

add_library(gpt_driver_xbee STATIC src/xbee_device.cpp)
target_include_directories(gpt_driver_xbee PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gpt_driver_xbee PUBLIC gpt_xbee_codec gpt_backend gpt_serial gpt_yamlcheck PRIVATE gpt_rt gpt_warnings)
