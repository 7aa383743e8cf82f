# libFuzzer targets (cmake/GptFuzz.cmake): built by clang in build/fuzz, run
# by ctest with label fuzz (short) and fuzz-long (opt-in).
gpt_add_fuzzer(NAME fuzz_config SOURCES fuzz_config.cpp LIBRARIES gpt_config CORPUS config)
gpt_add_fuzzer(NAME fuzz_scenario SOURCES fuzz_scenario.cpp LIBRARIES gpt_assembly gpt_plant CORPUS scenario)
gpt_add_fuzzer(NAME fuzz_xbee SOURCES fuzz_xbee.cpp LIBRARIES gpt_xbee_codec CORPUS xbee)
gpt_add_fuzzer(NAME fuzz_mcu SOURCES fuzz_mcu.cpp LIBRARIES gpt_mcu_protocol CORPUS mcu)
gpt_add_fuzzer(NAME fuzz_slcan SOURCES fuzz_slcan.cpp LIBRARIES gpt_canopen CORPUS slcan)
gpt_add_fuzzer(NAME fuzz_canopen SOURCES fuzz_canopen.cpp LIBRARIES gpt_canopen CORPUS canopen)
gpt_add_fuzzer(NAME fuzz_command_check SOURCES fuzz_command_check.cpp LIBRARIES gpt_dds CORPUS command_check)
