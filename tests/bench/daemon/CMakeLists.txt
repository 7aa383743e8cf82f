# Benchmarks of the gptd runtime (label bench; not part of the pass/fail suite).
add_executable(gptd_rtf_bench gptd_rtf_bench.cpp)
target_link_libraries(gptd_rtf_bench PRIVATE gpt_warnings)
add_dependencies(gptd_rtf_bench gptd)
add_test(NAME gptd_rtf_bench COMMAND gptd_rtf_bench $<TARGET_FILE:gptd> 3)
set_tests_properties(gptd_rtf_bench PROPERTIES LABELS bench TIMEOUT 600)

add_executable(gpt_spsc_ring_bench spsc_ring_bench.cpp)
target_link_libraries(gpt_spsc_ring_bench PRIVATE gpt_runtime benchmark::benchmark Threads::Threads gpt_warnings)
add_test(NAME gpt_spsc_ring_bench COMMAND gpt_spsc_ring_bench --benchmark_min_time=0.2)
set_tests_properties(gpt_spsc_ring_bench PROPERTIES LABELS bench TIMEOUT 300)
