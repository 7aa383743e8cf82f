# The adaptive identification runner of gpt-identify (§2.3.2) against the
# virtual plant's shaft (label integration).
if(NOT TARGET gpt_identify)
  message(STATUS "tests/integration/identify: gpt_identify not defined, skipping")
  return()
endif()
gpt_add_gtest(NAME gpt_identify_test
  SOURCES test_identify_run.cpp
  LIBS gpt_identify
  LABELS integration
  TIMEOUT 300)
