# The gptd runtime: the one tick (session), the fixed-rate loop, rings,
# recorder, systemd notify/watchdog, status line. It links no plant and no
# driver: devices arrive through the DeviceSet, simulation through SimLink.
add_library(gpt_runtime STATIC
  src/control_loop.cpp
  src/durable_file.cpp
  src/loop_stats.cpp
  src/notify.cpp
  src/recorder.cpp
  src/run_summary.cpp
  src/session.cpp
  src/status_line.cpp
  src/telemetry.cpp)
target_include_directories(gpt_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gpt_runtime
  PUBLIC gpt_core gpt_backend gpt_rt gpt_recording gpt_panel Threads::Threads
  PRIVATE spdlog::spdlog yaml-cpp gpt_yamlcheck ${CMAKE_DL_LIBS} gpt_warnings)
# libsystemd's header only: src/notify.cpp loads the library under a
# service manager.
target_include_directories(gpt_runtime PRIVATE ${SYSTEMD_INCLUDE_DIRS})
add_library(gpt::runtime ALIAS gpt_runtime)

