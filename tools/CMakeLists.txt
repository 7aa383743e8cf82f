# Operator tools (gptctl, gpt-record) arrive with the DDS issue.
add_subdirectory(gptctl)
add_subdirectory(gpt-record)
add_subdirectory(analysis)
add_subdirectory(gpt-console)
add_subdirectory(gpt-identify)
add_subdirectory(gpt-plant)
# DDS Security material (docs/security.md), installed as gpt-dds-security.
install(PROGRAMS dds-security DESTINATION ${CMAKE_INSTALL_BINDIR} RENAME gpt-dds-security)
