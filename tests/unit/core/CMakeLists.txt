# Unit tests of the control core (label: unit).
gpt_add_gtest(NAME gpt_core_test
  SOURCES test_laws.cpp test_ident.cpp test_state_machine.cpp test_properties.cpp test_contracts.cpp test_safety.cpp test_actuators.cpp
    test_tether.cpp test_free_pull.cpp test_recoil.cpp test_calibration.cpp test_force_loop.cpp test_gait_predictor.cpp test_interval_history.cpp
  LIBS gpt_core rapidcheck
  LABELS unit TIMEOUT 120)

# Separate binary: it replaces the global operator new/delete.
gpt_add_gtest(NAME gpt_core_no_alloc_test
  SOURCES test_no_alloc.cpp
  LIBS gpt_core
  LABELS unit TIMEOUT 120)

# The transition table against the SPIN model, and SPIN's proofs on it
# (needs Debian's spin and a C compiler; skips saying so without them).
gpt_add_gtest(NAME gpt_core_model_test
  SOURCES test_model.cpp
  LIBS gpt_core
  LABELS unit TIMEOUT 300)
target_compile_definitions(gpt_core_model_test PRIVATE GPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# 100 000 random input sequences against the transition table (rapidcheck).
gpt_add_gtest(NAME gpt_supervisor_random_test
  SOURCES test_supervisor_random.cpp
  LIBS gpt_core rapidcheck
  LABELS fuzz TIMEOUT 600)
