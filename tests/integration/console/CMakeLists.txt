# gpt-console: the command pre-check (unit), the HTTP API and WebSocket
# against a real `gptd --sim` (integration, DDS domains 201 and 203) and the
# page in headless Chromium driven by Selenium (integration, domain 202).
gpt_add_gtest(NAME gpt_console_command_json_test SOURCES test_command_json.cpp LIBS gpt_console
  LABELS unit TIMEOUT 60)
gpt_add_gtest(NAME gpt_console_auth_test SOURCES test_console_auth.cpp LIBS gpt_console
  LABELS unit TIMEOUT 120)

# Debian's Python 3 (python3-pytest, python3-selenium): /usr/bin/python3, not
# whatever python3 comes first on PATH.
find_program(GPT_CONSOLE_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT GPT_CONSOLE_PYTHON)
  message(WARNING "gpt-console tests: /usr/bin/python3 not found; the API and browser tests are not registered")
  return()
endif()

set(_env
  "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/config/dds/loopback.xml"
  "GPT_GPTD=${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/gptd"
  "GPT_CONSOLE=$<TARGET_FILE:gpt-console>")
set(_pytest ${GPT_CONSOLE_PYTHON} -m pytest -v -rs -p no:cacheprovider)

add_test(NAME gpt_console_api
  COMMAND ${_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/test_console_api.py)
set_tests_properties(gpt_console_api PROPERTIES LABELS integration TIMEOUT 300
  ENVIRONMENT "${_env};GPT_TEST_DOMAIN=201;GPT_TEST_NO_DAEMON_DOMAIN=203")

set(_out ${CMAKE_CURRENT_BINARY_DIR}/browser-output)
add_test(NAME gpt_console_browser
  COMMAND ${_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/test_console_browser.py)
set_tests_properties(gpt_console_browser PROPERTIES LABELS integration TIMEOUT 300
  ENVIRONMENT "${_env};GPT_TEST_DOMAIN=202;GPT_TEST_OUTPUT=${_out}"
  # pytest -rs prints "SKIPPED [1] ...: reason" when chromium is absent
  SKIP_REGULAR_EXPRESSION "SKIPPED \\[")

add_test(NAME gpt_console_firefox
  COMMAND ${_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/test_console_firefox.py)
set_tests_properties(gpt_console_firefox PROPERTIES LABELS integration TIMEOUT 300
  ENVIRONMENT "${_env};GPT_TEST_DOMAIN=204;GPT_TEST_OUTPUT=${CMAKE_CURRENT_BINARY_DIR}/firefox-output"
  SKIP_REGULAR_EXPRESSION "SKIPPED \\[")

# Beyond loopback: TLS, operator logins, one DDS Security identity per login,
# against a secured daemon (DDS domain 230; its own lock, as every test that
# runs a daemon on a domain shares it with nobody).
set(_remote_env "${_env};GPT_TEST_DOMAIN=230;GPT_DDS_SECURITY_TOOL=${PROJECT_SOURCE_DIR}/tools/dds-security")
add_test(NAME gpt_console_remote
  COMMAND ${_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/test_console_remote.py)
set_tests_properties(gpt_console_remote PROPERTIES LABELS integration TIMEOUT 300
  RESOURCE_LOCK gpt_dds_domain_230
  ENVIRONMENT "${_remote_env}"
  SKIP_REGULAR_EXPRESSION "SKIPPED \\[")

add_test(NAME gpt_console_remote_browser
  COMMAND ${_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/test_console_remote_browser.py)
set_tests_properties(gpt_console_remote_browser PROPERTIES LABELS integration TIMEOUT 300
  RESOURCE_LOCK gpt_dds_domain_230
  ENVIRONMENT "${_remote_env};GPT_TEST_OUTPUT=${CMAKE_CURRENT_BINARY_DIR}/remote-browser-output"
  SKIP_REGULAR_EXPRESSION "SKIPPED \\[")
