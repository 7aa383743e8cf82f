# DDS telemetry latency benchmark (label bench; informative, not pass/fail on numbers).
add_executable(gpt_dds_latency_bench dds_latency_bench.cpp)
target_link_libraries(gpt_dds_latency_bench PRIVATE gpt_dds gpt_warnings)
target_compile_definitions(gpt_dds_latency_bench PRIVATE
  GPT_DDS_LOOPBACK_XML="${PROJECT_SOURCE_DIR}/config/dds/loopback.xml")
add_test(NAME gpt_dds_latency_bench COMMAND gpt_dds_latency_bench 5 175)
set_tests_properties(gpt_dds_latency_bench PROPERTIES LABELS bench TIMEOUT 120)
