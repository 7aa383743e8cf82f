# Hardware-in-the-loop with the motor on a CANopen drive (label integration):
# gptd's xbee, mcu and canopen drivers against gpt-plant --actuators can over
# pseudo-terminals in real time: one 9 s trial compared with the in-process
# run, and a 10 s run that unplugs the CAN adapter mid-trial and corrupts
# the wires. DDS domains 223, 225-226.
if(NOT GPT_PYTHON3)
  find_program(GPT_PYTHON3 python3)
endif()
execute_process(COMMAND ${GPT_PYTHON3} -c "import pytest, pandas, numpy, yaml" RESULT_VARIABLE _gpt_can_py OUTPUT_QUIET ERROR_QUIET)
if(_gpt_can_py EQUAL 0)
  add_test(NAME hil.test_hil_can
    COMMAND ${GPT_PYTHON3} -m pytest -rs -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_hil_can.py)
  set_tests_properties(hil.test_hil_can PROPERTIES LABELS integration TIMEOUT 600 RUN_SERIAL TRUE
    ENVIRONMENT "GPT_BUILD_DIR=${CMAKE_BINARY_DIR};GPT_SOURCE_DIR=${CMAKE_SOURCE_DIR}"
    SKIP_REGULAR_EXPRESSION "= [0-9]+ skipped in")
else()
  add_test(NAME hil.test_hil_can COMMAND ${CMAKE_COMMAND} -E echo "skipped: ${GPT_PYTHON3} lacks pytest/pandas/numpy/yaml")
  set_tests_properties(hil.test_hil_can PROPERTIES LABELS integration SKIP_REGULAR_EXPRESSION "skipped:")
endif()
