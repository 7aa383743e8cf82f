# The live panel (gpt/panel) and the end-of-run summary (gpt/runtime/run_summary).
gpt_add_gtest(NAME gpt_panel_test SOURCES test_panel.cpp LIBS gpt_panel util LABELS unit TIMEOUT 60)
gpt_add_gtest(NAME gpt_run_summary_test SOURCES test_run_summary.cpp LIBS gpt_runtime LABELS unit TIMEOUT 60)
target_compile_definitions(gpt_panel_test PRIVATE GPT_SOURCE_DIR="${gptd_SOURCE_DIR}")
