# Serial lines for the drivers: raw non-blocking tty ports with classified
# errors, a lock-free newest-value hand-over, the link counters a driver
# keeps (as the device seam's DeviceCounters), and pty masters for emulators.
add_library(gpt_serial STATIC src/port.cpp src/pty.cpp)
target_include_directories(gpt_serial PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gpt_serial PUBLIC gpt_backend Threads::Threads PRIVATE gpt_warnings)
add_library(gpt::serial ALIAS gpt_serial)
