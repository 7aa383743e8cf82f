# Validation of the virtual plant through the loop gptd ships (the runtime's
# Session); the plant itself never includes gpt/core headers.
if(NOT TARGET gpt_plant OR NOT TARGET gpt_core)
  message(STATUS "tests/integration/plant: gpt_plant or gpt_core not defined, skipping")
  return()
endif()
gpt_add_gtest(NAME gpt_plant_integration_test
  SOURCES test_verification.cpp test_physics.cpp test_backend.cpp test_walker.cpp test_same_loop.cpp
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
