# Benchmark of one Controller::step in a walking-like input pattern.
add_executable(bench_core_step bench_core_step.cpp)
target_link_libraries(bench_core_step PRIVATE gpt_core benchmark::benchmark gpt_warnings)
add_test(NAME bench_core_step COMMAND bench_core_step --benchmark_repetitions=5
         --benchmark_report_aggregates_only=true)
set_tests_properties(bench_core_step PROPERTIES LABELS bench TIMEOUT 300)
