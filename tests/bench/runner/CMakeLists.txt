# tools/bench --quick, checked for the shape of its JSON (label bench, opt-in:
# `ctest --test-dir build -L bench -R bench_quick`). About two minutes; it
# runs gptd in real time (SCHED_FIFO when root), on DDS domains 212/213.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME gpt_bench_quick_json
  COMMAND ${Python3_EXECUTABLE} -m pytest -v -rs -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_bench_json.py)
set_tests_properties(gpt_bench_quick_json PROPERTIES LABELS bench TIMEOUT 900 RUN_SERIAL TRUE
  ENVIRONMENT "GPT_BENCH=${PROJECT_SOURCE_DIR}/tools/bench;GPT_BUILD_DIR=${CMAKE_BINARY_DIR};CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/config/dds/loopback.xml")
