# The live panel in real terminals (tmux) and without one, and the
# end-of-run summary against the recording (build/bin/gptd, build/bin/gptctl
# as subprocesses; DDS domains 211..214).
gpt_add_gtest(NAME gpt_panel_integration_test SOURCES test_panel_terminal.cpp
  LIBS Threads::Threads LABELS integration TIMEOUT 300)
target_compile_definitions(gpt_panel_integration_test PRIVATE
  GPTD_BIN="$<TARGET_FILE:gptd>"
  GPTCTL_BIN="$<TARGET_FILE:gptctl>"
  GPT_SOURCE_DIR="${gptd_SOURCE_DIR}")
add_dependencies(gpt_panel_integration_test gptd gptctl)
