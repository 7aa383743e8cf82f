# DDS integration tests: real Cyclone DDS on loopback.
gpt_add_gtest(NAME gpt_dds_test SOURCES test_dds.cpp LIBS gpt_dds LABELS integration TIMEOUT 120)
target_compile_definitions(gpt_dds_test PRIVATE
  GPT_DDS_LOOPBACK_XML="${PROJECT_SOURCE_DIR}/config/dds/loopback.xml"
  GPT_GPTCTL="$<TARGET_FILE:gptctl>"
  GPT_RECORD="$<TARGET_FILE:gpt-record>"
  GPT_GPTD="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/gptd")
add_dependencies(gpt_dds_test gptctl gpt-record)
if(TARGET gptd)
  add_dependencies(gpt_dds_test gptd)  # the end-to-end case (skips until gptd has --dds-domain)
endif()
gpt_add_gtest(NAME gpt_dds_core_agreement_test SOURCES test_core_agreement.cpp LIBS gpt_dds gpt_core
  LABELS integration TIMEOUT 60)
# Fair and bounded commands: the validator's per-writer sequence numbers and
# rate limit (pure, no DDS traffic).
gpt_add_gtest(NAME gpt_command_fairness_test SOURCES test_command_fairness.cpp LIBS gpt_dds LABELS unit TIMEOUT 60)
