# Plant benchmark: 60 s walking trial, plant + control core, virtual
# time. Registered with add_test (label bench); prints a table, never asserts
# a time. Run: build/bin/gpt_plant_bench [repetitions]
if(NOT TARGET gpt_plant OR NOT TARGET gpt_core)
  return()
endif()
add_executable(gpt_plant_bench bench_plant.cpp)
target_link_libraries(gpt_plant_bench PRIVATE gpt_assembly gpt_plant gpt_core gpt_warnings)
add_test(NAME gpt_plant_bench COMMAND gpt_plant_bench 3)
set_tests_properties(gpt_plant_bench PROPERTIES LABELS bench TIMEOUT 120)

# Figure 2's reference of tools/bench (docs/performance.md): the same trial
# stepped by fixed-step RK4 at the step that matches CVODE; JSON on stdout.
add_executable(gpt_bench_rk4 rk4_reference.cpp)
target_link_libraries(gpt_bench_rk4 PRIVATE gpt_assembly gpt_config gpt_plant gpt_core gpt_warnings)
