# The device seam (the port between the control core and every device
# component) and the simulation side channel's interface.
add_library(gpt_backend STATIC src/device.cpp)
target_include_directories(gpt_backend PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gpt_backend PUBLIC Threads::Threads PRIVATE gpt_warnings)
add_library(gpt::backend ALIAS gpt_backend)
add_subdirectory(mock)
add_subdirectory(serial)

add_subdirectory(xbee)
add_subdirectory(mcu)
add_subdirectory(canopen)
add_subdirectory(daq)
