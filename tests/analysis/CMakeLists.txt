# pytest suites of gpt-analyze / gpt-calibrate (tools/analysis), one ctest
# test per file. `unit`: synthetic recordings and calibration pairs;
# `integration`: gptd --sim --fast runs of shipped scenarios, analysed.
# A file whose tests all skip is reported by ctest as skipped.
execute_process(COMMAND ${GPT_PYTHON3} -c "import pytest" RESULT_VARIABLE _gpt_pytest_rc OUTPUT_QUIET ERROR_QUIET)
set(_unit test_recording test_verification test_pilot test_calibrate test_calibration_run test_controller)
set(_integration test_end_to_end test_identify test_force_display test_recalibrate test_evidence)
foreach(t IN LISTS _unit _integration)
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${t}.py)
    continue()
  endif()
  if(t IN_LIST _unit)
    set(_label unit)
    set(_timeout 300)
  else()
    set(_label integration)
    set(_timeout 1800)
  endif()
  if(GPT_ANALYSIS_PYTHON_OK AND _gpt_pytest_rc EQUAL 0)
    add_test(NAME analysis.${t}
      COMMAND ${GPT_PYTHON3} -m pytest -rs -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/${t}.py)
    set_tests_properties(analysis.${t} PROPERTIES
      LABELS ${_label} TIMEOUT ${_timeout}
      ENVIRONMENT "GPT_BUILD_DIR=${CMAKE_BINARY_DIR};GPT_SOURCE_DIR=${CMAKE_SOURCE_DIR};MPLBACKEND=Agg"
      SKIP_REGULAR_EXPRESSION "= [0-9]+ skipped in")
  else()
    add_test(NAME analysis.${t} COMMAND ${CMAKE_COMMAND} -E echo
      "skipped: ${GPT_PYTHON3} lacks numpy/scipy/pandas/matplotlib/yaml/pytest (see tools/setup)")
    set_tests_properties(analysis.${t} PROPERTIES LABELS ${_label} SKIP_REGULAR_EXPRESSION "skipped:")
  endif()
endforeach()
