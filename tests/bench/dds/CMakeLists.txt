# DDS telemetry latency benchmarks (label bench; informative, not pass/fail on numbers).
# Both run serially (no other test beside them) and on their own domains:
# 175/176 the stand-in producer bench, 177/178 the real-daemon bench.
add_executable(gpt_dds_latency_bench dds_latency_bench.cpp)
target_link_libraries(gpt_dds_latency_bench PRIVATE gpt_dds gpt_warnings)
target_compile_definitions(gpt_dds_latency_bench PRIVATE
  GPT_DDS_LOOPBACK_XML="${PROJECT_SOURCE_DIR}/config/dds/loopback.xml")
add_test(NAME gpt_dds_latency_bench COMMAND gpt_dds_latency_bench 5 175)
set_tests_properties(gpt_dds_latency_bench PROPERTIES LABELS bench TIMEOUT 120 RUN_SERIAL TRUE
  ENVIRONMENT "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/config/dds/loopback.xml")

# The real daemon: gptd --sim publishing telemetry at 1 kHz vs --no-dds,
# A/B/A/B, 10 s each, beside ddsperf ping (about 55 s).
if(TARGET gptd)
  add_executable(gpt_dds_daemon_bench dds_daemon_bench.cpp)
  target_link_libraries(gpt_dds_daemon_bench PRIVATE gpt_dds gpt_warnings)
  target_compile_definitions(gpt_dds_daemon_bench PRIVATE
    GPT_DDS_LOOPBACK_XML="${PROJECT_SOURCE_DIR}/config/dds/loopback.xml")
  add_dependencies(gpt_dds_daemon_bench gptd)
  add_test(NAME gpt_dds_daemon_bench COMMAND gpt_dds_daemon_bench $<TARGET_FILE:gptd> 10 2 177)
  set_tests_properties(gpt_dds_daemon_bench PROPERTIES LABELS bench TIMEOUT 150 RUN_SERIAL TRUE
    ENVIRONMENT "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/config/dds/loopback.xml")
endif()
