# Soak (label soak, opt-in; excluded by the test presets): hours of simulated
# training, GPT_SOAK_HOURS (default 8). About 2 minutes of wall time per
# simulated hour on a 2-core machine, and a few GB of trial files on the way
# (each walker's are removed after checking).
gpt_add_gtest(NAME gpt_soak_test SOURCES test_soak.cpp LIBS gpt_recording LABELS soak TIMEOUT 7200)
target_compile_definitions(gpt_soak_test PRIVATE GPTD_BIN="$<TARGET_FILE:gptd>" GPT_SOURCE_DIR="${gptd_SOURCE_DIR}")
add_dependencies(gpt_soak_test gptd)
