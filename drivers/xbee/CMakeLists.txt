# The wearable radio: XBee API frame codec and payload (pure), and the
# "xbee" device component.
add_library(gpt_xbee_codec STATIC src/codec.cpp)
target_include_directories(gpt_xbee_codec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gpt_xbee_codec PRIVATE gpt_warnings)
