# Unit tests of the plant's sensor models, fault timeline and scenario loader
#. Fast (label unit); link gpt_plant.
if(NOT TARGET gpt_plant)
  message(STATUS "tests/unit/plant: gpt_plant not defined, skipping")
  return()
endif()
gpt_add_gtest(NAME gpt_plant_sensors_scenario_test
  SOURCES test_scenario.cpp test_scenario_yaml.cpp test_sensors.cpp test_no_alloc.cpp
  LIBS gpt_plant rapidcheck
  LABELS unit
  TIMEOUT 60)
target_compile_definitions(gpt_plant_sensors_scenario_test PRIVATE
  GPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gpt_add_gtest(NAME gpt_plant_fixed_size_ops_test
  SOURCES test_fixed_size_ops.cpp
  LIBS gpt_plant SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense
  LABELS unit
  TIMEOUT 60)
