# Small real-time library for the runtime and for drivers: the lock-free
# SPSC ring, the monotonic clock, control-thread set-up (SCHED_FIFO,
# mlockall, CPU pinning, FTZ/DAZ).
add_library(gpt_rt STATIC src/rt.cpp)
target_include_directories(gpt_rt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gpt_rt PUBLIC Threads::Threads PRIVATE gpt_warnings)
