# Who may command the device (docs/security.md): DDS Security, fair command
# lanes, the hardened unit. DDS domains 200..209.
#  * gpt_secured_daemon_test: gptd with identities from tools/dds-security (domains 205 and 207)
#  * gpt_command_lanes_test: floods, bursts, forged and replayed sequence numbers (domain 206)
#  * gpt_unit_exposure_test: systemd-analyze security of the shipped unit
gpt_add_gtest(NAME gpt_secured_daemon_test SOURCES test_secured_daemon.cpp
  LIBS gpt_dds Threads::Threads LABELS integration TIMEOUT 300 RESOURCE_LOCK dds_domains_205_207
  RUN_SERIAL)  # the 100 ms Stop bound under a flood is measured in real time
target_compile_definitions(gpt_secured_daemon_test PRIVATE
  GPTD_BIN="$<TARGET_FILE:gptd>" GPTCTL_BIN="$<TARGET_FILE:gptctl>" GPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GPT_DDS_SECURITY_TOOL="${PROJECT_SOURCE_DIR}/tools/dds-security"
  GPT_DDS_LOOPBACK_XML="${PROJECT_SOURCE_DIR}/config/dds/loopback.xml")
add_dependencies(gpt_secured_daemon_test gptd gptctl)

gpt_add_gtest(NAME gpt_command_lanes_test SOURCES test_command_lanes.cpp
  LIBS gpt_dds Threads::Threads LABELS integration TIMEOUT 300 RESOURCE_LOCK dds_domain_206 RUN_SERIAL)
target_compile_definitions(gpt_command_lanes_test PRIVATE GPTD_BIN="$<TARGET_FILE:gptd>")
add_dependencies(gpt_command_lanes_test gptd)

find_program(GPT_SYSTEMD_ANALYZE systemd-analyze)
add_test(NAME gpt_unit_exposure_test
  COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/unit_exposure_test.sh ${PROJECT_SOURCE_DIR}/systemd/gptd.service 2.0)
set_tests_properties(gpt_unit_exposure_test PROPERTIES LABELS integration TIMEOUT 60 SKIP_RETURN_CODE 77)
