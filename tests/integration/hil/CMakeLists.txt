# Hardware-in-the-loop tests (label integration): gptd's real serial drivers
# against gpt-plant over pseudo-terminals, in real time (about 25 s in all:
# a 9 s trial compared with the same scenario in-process, and an 11 s
# unplug/replug/corruption run). DDS domains 220-222 and 224.
if(NOT GPT_PYTHON3)
  find_program(GPT_PYTHON3 python3)
endif()
execute_process(COMMAND ${GPT_PYTHON3} -c "import pytest, pandas, numpy, yaml" RESULT_VARIABLE _gpt_hil_py OUTPUT_QUIET ERROR_QUIET)
if(_gpt_hil_py EQUAL 0)
  add_test(NAME hil.test_hil
    COMMAND ${GPT_PYTHON3} -m pytest -rs -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_hil.py)
  set_tests_properties(hil.test_hil PROPERTIES LABELS integration TIMEOUT 600 RUN_SERIAL TRUE
    ENVIRONMENT "GPT_BUILD_DIR=${CMAKE_BINARY_DIR};GPT_SOURCE_DIR=${CMAKE_SOURCE_DIR}"
    SKIP_REGULAR_EXPRESSION "= [0-9]+ skipped in")
else()
  add_test(NAME hil.test_hil COMMAND ${CMAKE_COMMAND} -E echo "skipped: ${GPT_PYTHON3} lacks pytest/pandas/numpy/yaml")
  set_tests_properties(hil.test_hil PROPERTIES LABELS integration SKIP_REGULAR_EXPRESSION "skipped:")
endif()
