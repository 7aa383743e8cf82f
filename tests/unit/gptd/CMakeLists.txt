# The gptd assembly: script translation and the device factory (label unit).
gpt_add_gtest(NAME gpt_assembly_test SOURCES test_assembly.cpp
  LIBS gpt_assembly LABELS unit TIMEOUT 60)
