# tools/bench --quick, checked for the shape of its JSON (label bench, opt-in:
# `ctest --test-dir build -L bench -R bench_quick`). About two minutes; it
# runs gptd in real time (SCHED_FIFO when root), on DDS domains 212/213.
# Debian's Python 3 (python3-pytest), not whatever python3 comes first on PATH.
find_program(GPT_BENCH_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT GPT_BENCH_PYTHON)
  message(WARNING "tools/bench test: /usr/bin/python3 not found; gpt_bench_quick_json is not registered")
  return()
endif()
add_test(NAME gpt_bench_quick_json
  COMMAND ${GPT_BENCH_PYTHON} -m pytest -v -rs -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_bench_json.py)
set_tests_properties(gpt_bench_quick_json PROPERTIES LABELS bench TIMEOUT 900 RUN_SERIAL TRUE
  ENVIRONMENT "GPT_BENCH=${PROJECT_SOURCE_DIR}/tools/bench;GPT_BUILD_DIR=${CMAKE_BINARY_DIR};CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/config/dds/loopback.xml")
