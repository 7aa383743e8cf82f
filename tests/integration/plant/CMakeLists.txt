# Validation of the virtual plant through the loop gptd ships (the runtime's
# Session); the plant itself never includes gpt/core headers.
if(NOT TARGET gpt_plant OR NOT TARGET gpt_core)
  message(STATUS "tests/integration/plant: gpt_plant or gpt_core not defined, skipping")
  return()
endif()
gpt_add_gtest(NAME gpt_plant_integration_test
  SOURCES test_verification.cpp test_physics.cpp test_backend.cpp test_walker.cpp test_walker_gait.cpp test_same_loop.cpp
  LIBS gpt_assembly gpt_plant gpt_core gpt_recording
  LABELS integration
  TIMEOUT 200)
target_compile_definitions(gpt_plant_integration_test PRIVATE GPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GPTD_BIN="$<TARGET_FILE:gptd>")
add_dependencies(gpt_plant_integration_test gptd)
# Own executable: it replaces malloc/operator new for the whole binary.
gpt_add_gtest(NAME gpt_plant_no_alloc_test
  SOURCES test_no_alloc.cpp
  LIBS gpt_plant
  LABELS integration
  TIMEOUT 60)
target_compile_definitions(gpt_plant_no_alloc_test PRIVATE GPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Safety under faults: what the person feels (true tension, pelvis speed)
# when a switch sticks, the person stops, the operator stops mid-step.
gpt_add_gtest(NAME gpt_safety_integration_test
  SOURCES test_safety.cpp
  LIBS gpt_assembly gpt_plant gpt_core
  LABELS integration
  TIMEOUT 300)
target_compile_definitions(gpt_safety_integration_test PRIVATE GPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The fault matrix of docs/safety.md: one trial per fault, read from the recording.
gpt_add_gtest(NAME gpt_fault_matrix_test
  SOURCES test_fault_matrix.cpp
  LIBS gpt_assembly gpt_plant gpt_core
  LABELS integration
  TIMEOUT 600)
target_compile_definitions(gpt_fault_matrix_test PRIVATE GPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Walkers drawn at random over the ranges the scenario loader accepts, both
# shipped configurations: the safety invariants on every tick.
gpt_add_gtest(NAME gpt_random_walkers_test
  SOURCES test_random_walkers.cpp
  LIBS gpt_assembly gpt_plant gpt_core gpt_config
  LABELS integration
  TIMEOUT 300)
target_compile_definitions(gpt_random_walkers_test PRIVATE GPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The same tests with 1000 walkers each (label soak, opt-in; about 5 minutes).
add_test(NAME RandomWalkers.Soak COMMAND gpt_random_walkers_test)
set_tests_properties(RandomWalkers.Soak PROPERTIES LABELS soak TIMEOUT 3600 ENVIRONMENT "GPT_RANDOM_WALKERS=1000")
# Every number of the field list at either end of its range over both
# shipped configurations: the outputs stay bounded (DESIGN §9.3).
gpt_add_gtest(NAME gpt_config_extremes_test
  SOURCES test_config_extremes.cpp
  LIBS gpt_assembly gpt_plant gpt_core gpt_config
  LABELS integration
  TIMEOUT 600)
target_compile_definitions(gpt_config_extremes_test PRIVATE GPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Controller options beyond the seed: the verification scenarios with
# config/gpt.yaml and config/gpt-plus.yaml side by side (docs/control-core.md).
gpt_add_gtest(NAME gpt_control_options_test
  SOURCES test_control_options.cpp
  LIBS gpt_assembly gpt_plant gpt_core gpt_config
  LABELS integration
  TIMEOUT 600)
target_compile_definitions(gpt_control_options_test PRIVATE GPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GPTD_BIN="$<TARGET_FILE:gptd>")
add_dependencies(gpt_control_options_test gptd)
# Predictive gait timing (predict.enabled): onset and termination with and
# without it on the healthy and fast walkers, the fallback on an irregular one.
gpt_add_gtest(NAME gpt_predict_integration_test
  SOURCES test_predict.cpp
  LIBS gpt_assembly gpt_plant gpt_core gpt_config
  LABELS integration
  TIMEOUT 600)
target_compile_definitions(gpt_predict_integration_test PRIVATE GPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The pilot study of §3.4.2 on the simulated participant and on other walkers:
# gptd --sim --fast on config/scenarios/pilot-*.yaml, gpt-analyze --json on the
# recordings, the §3.5.2 pattern asserted (pytest; skipped without the Python
# packages of tools/setup).
execute_process(COMMAND ${GPT_PYTHON3} -c "import pytest, yaml" RESULT_VARIABLE _gpt_pilot_py_rc
  OUTPUT_QUIET ERROR_QUIET)
if(GPT_ANALYSIS_PYTHON_OK AND _gpt_pilot_py_rc EQUAL 0)
  add_test(NAME plant.pilot_pattern
    COMMAND ${GPT_PYTHON3} -m pytest -rs -s -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_pilot_pattern.py)
  set_tests_properties(plant.pilot_pattern PROPERTIES
    LABELS integration TIMEOUT 600
    ENVIRONMENT "GPT_BUILD_DIR=${CMAKE_BINARY_DIR};GPT_SOURCE_DIR=${CMAKE_SOURCE_DIR};MPLBACKEND=Agg"
    SKIP_REGULAR_EXPRESSION "= [0-9]+ skipped in")
else()
  add_test(NAME plant.pilot_pattern COMMAND ${CMAKE_COMMAND} -E echo
    "skipped: ${GPT_PYTHON3} lacks numpy/scipy/pandas/matplotlib/yaml/pytest (see tools/setup)")
  set_tests_properties(plant.pilot_pattern PROPERTIES LABELS integration SKIP_REGULAR_EXPRESSION "skipped:")
endif()
