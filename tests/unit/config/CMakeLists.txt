gpt_add_gtest(NAME test_config SOURCES test_config.cpp test_config_base.cpp test_yamlcheck.cpp test_strict_input.cpp test_canonical_yaml.cpp
  test_shipped_hil_configs.cpp
  LIBS gpt_config gpt_yamlcheck rapidcheck LABELS unit)
target_compile_definitions(test_config PRIVATE GPT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
