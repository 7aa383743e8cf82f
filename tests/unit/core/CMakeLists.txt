# Unit tests of the control core (label: unit).
gpt_add_gtest(NAME gpt_core_test
  SOURCES test_laws.cpp test_ident.cpp test_state_machine.cpp test_properties.cpp test_contracts.cpp test_safety.cpp test_actuators.cpp
  LIBS gpt_core rapidcheck
  LABELS unit TIMEOUT 120)

# Separate binary: it replaces the global operator new/delete.
gpt_add_gtest(NAME gpt_core_no_alloc_test
  SOURCES test_no_alloc.cpp
  LIBS gpt_core
  LABELS unit TIMEOUT 120)
