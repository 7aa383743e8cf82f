# Benchmark of one Controller::step in a walking-like input pattern.
add_executable(bench_core_step bench_core_step.cpp)
target_link_libraries(bench_core_step PRIVATE gpt_core benchmark::benchmark gpt_warnings)
add_test(NAME bench_core_step COMMAND bench_core_step --benchmark_repetitions=5
         --benchmark_report_aggregates_only=true)
set_tests_properties(bench_core_step PROPERTIES LABELS bench TIMEOUT 300)

# Figure 1 of tools/bench (docs/performance.md): control step timing and
# allocations per step, one JSON object on stdout.
add_executable(gpt_bench_step step_figure.cpp)
target_link_libraries(gpt_bench_step PRIVATE gpt_core gpt_warnings)
