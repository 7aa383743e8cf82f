# CANopen (CiA 301 / CiA 402) for a torque drive: pure codecs, the master,
# the drive emulator and the slcan adapter emulation (no I/O).
add_library(gpt_canopen STATIC
  src/cia301.cpp src/cia402.cpp src/master.cpp src/drive_emulator.cpp src/slcan.cpp src/slcan_server.cpp)
target_include_directories(gpt_canopen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gpt_canopen PRIVATE gpt_warnings)

# The transports (SocketCAN, slcan over a serial line) and the "canopen"
# device component with its own I/O thread.
add_library(gpt_canopen_io STATIC
  src/io/socketcan.cpp src/io/slcan_transport.cpp src/io/canopen_device.cpp src/io/slcan_pty_drive.cpp)
target_include_directories(gpt_canopen_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gpt_canopen_io PUBLIC gpt_canopen gpt_serial gpt_backend gpt_yamlcheck gpt_rt Threads::Threads
  PRIVATE gpt_warnings)
