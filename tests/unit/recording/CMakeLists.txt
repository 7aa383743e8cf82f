# The trial CSV schema, writer and reader (label unit).
gpt_add_gtest(NAME gpt_recording_test SOURCES test_schema.cpp
  LIBS gpt_recording gpt_core LABELS unit TIMEOUT 60)
