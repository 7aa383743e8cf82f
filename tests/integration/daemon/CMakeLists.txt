# gptd runtime tests.
#  * gpt_runtime_units_test: pieces that need neither core nor plant (label unit)
#  * gpt_control_loop_test:  the loop with a fake backend and the real core (label unit)
#  * gptd_integration_test:  build/bin/gptd as a subprocess (label integration)
gpt_add_gtest(NAME gpt_runtime_units_test SOURCES test_runtime_units.cpp
  LIBS gpt_runtime yaml-cpp LABELS unit TIMEOUT 60)
gpt_add_gtest(NAME gpt_control_loop_test SOURCES test_control_loop.cpp test_session.cpp
  LIBS gpt_runtime gpt_core LABELS unit TIMEOUT 60)
gpt_add_gtest(NAME gptd_integration_test SOURCES test_gptd.cpp
  LIBS Threads::Threads yaml-cpp LABELS integration TIMEOUT 300)
target_compile_definitions(gptd_integration_test PRIVATE
  GPTD_BIN="$<TARGET_FILE:gptd>"
  GPT_SOURCE_DIR="${gptd_SOURCE_DIR}")
add_dependencies(gptd_integration_test gptd)
#  * gpt_recording_integrity_test: checked recorder files, full disks (label unit;
#    the full-disk cases need a private tmpfs, i.e. root, and skip without)
gpt_add_gtest(NAME gpt_recording_integrity_test SOURCES test_recording_integrity.cpp
  LIBS gpt_runtime gpt_recording LABELS unit TIMEOUT 60)
#  * gptd_recording_test: gptd's start-up checks of the recording directory and a
#    disk filling up during a real-time trial (label integration; DDS domain 229;
#    needs a private mount namespace, i.e. root, and skips without)
#  * gptd_strict_input_test: gptd and gptctl refuse non-finite numbers, unknown
#    subcommands, repeated keys, FIFOs and directories as files (label integration; no DDS)
gpt_add_gtest(NAME gptd_recording_test SOURCES test_gptd_recording.cpp
  LIBS Threads::Threads LABELS integration TIMEOUT 300)
target_compile_definitions(gptd_recording_test PRIVATE
  GPTD_BIN="$<TARGET_FILE:gptd>" GPTCTL_BIN="$<TARGET_FILE:gptctl>")
gpt_add_gtest(NAME gptd_strict_input_test SOURCES test_gptd_strict_input.cpp
  LIBS Threads::Threads LABELS integration TIMEOUT 120)
target_compile_definitions(gptd_strict_input_test PRIVATE
  GPTD_BIN="$<TARGET_FILE:gptd>" GPTCTL_BIN="$<TARGET_FILE:gptctl>" GPT_SOURCE_DIR="${gptd_SOURCE_DIR}")
add_dependencies(gptd_strict_input_test gptd gptctl)
add_dependencies(gptd_recording_test gptd gptctl)
#  * gptd_command_flood_test: a 30 000-command flood from one participant and
#    another console's Stop (label integration; DDS domain 230)
gpt_add_gtest(NAME gptd_command_flood_test SOURCES test_gptd_command_flood.cpp
  LIBS gpt_dds Threads::Threads LABELS integration TIMEOUT 180)
target_compile_definitions(gptd_command_flood_test PRIVATE GPTD_BIN="$<TARGET_FILE:gptd>")
add_dependencies(gptd_command_flood_test gptd)
