# gptd runtime tests.
#  * gpt_runtime_units_test: pieces that need neither core nor plant (label unit)
#  * gpt_control_loop_test:  the loop with a fake backend and the real core (label unit)
#  * gptd_integration_test:  build/bin/gptd as a subprocess (label integration)
gpt_add_gtest(NAME gpt_runtime_units_test SOURCES test_runtime_units.cpp
  LIBS gpt_runtime LABELS unit TIMEOUT 60)
gpt_add_gtest(NAME gpt_control_loop_test SOURCES test_control_loop.cpp test_session.cpp
  LIBS gpt_runtime gpt_core LABELS unit TIMEOUT 60)
gpt_add_gtest(NAME gptd_integration_test SOURCES test_gptd.cpp
  LIBS Threads::Threads LABELS integration TIMEOUT 300)
target_compile_definitions(gptd_integration_test PRIVATE
  GPTD_BIN="$<TARGET_FILE:gptd>"
  GPT_SOURCE_DIR="${gptd_SOURCE_DIR}")
add_dependencies(gptd_integration_test gptd)
